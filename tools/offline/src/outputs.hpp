#pragma once
// What slict_offline writes into its output folder, and the run summary.
#include <string>
#include <vector>

#include "slict/app/system_options.hpp"
#include "slict/odometry/estimator.hpp"
#include "slict/odometry/sync.hpp"
#include "slict/offline/pipeline.hpp"

namespace slict::offline {

struct RunRecord {
  std::vector<odometry::ScanReport> reports;
  Time first_time, last_time;        // data span processed
  double processing_s = 0;
  double processing_cpu_s = 0;       // CPU time of the process over the run (all threads)
  odometry::SyncStatistics sync;
  std::string source_stats;
};

/// Writes trajectory.tum / trajectory.kitti (final window estimates), odometry.tum (the estimate when each
/// scan was processed), keyframes/ (a keyframe store), map_points.ply, map_surfels.ply, map.vdb, map.slictmap, report.json and, with ground truth, eval.json and
/// eval.png / eval.svg.
Result<OfflineSummary> write_outputs(const OfflineRequest& req, app::SystemOptions& options,
                                     const odometry::Estimator& estimator, const RunRecord& record);

}  // namespace slict::offline
