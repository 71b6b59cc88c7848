#pragma once
// What slict_offline writes into its output folder, and the run summary.
#include <string>
#include <vector>

#include "slict/app/system_options.hpp"
#include "slict/odometry/estimator.hpp"
#include "slict/odometry/odometry_epochs.hpp"
#include "slict/odometry/sync.hpp"
#include "slict/offline/pipeline.hpp"

namespace slict::offline {

class LoopReport;

struct RunRecord {
  std::vector<odometry::ScanReport> reports;
  Time first_time, last_time;        // data span processed
  double processing_s = 0;
  double processing_cpu_s = 0;       // CPU time of the process over the run (all threads)
  odometry::SyncStatistics sync;
  std::string source_stats;
  const odometry::OdometryEpochs* epochs = nullptr;  // the estimator's frames and corrections
  const LoopReport* loop = nullptr;  // when loop closure ran
};

/// The meta key of the keyframes.db slict_offline writes (value 1): a later run into the same folder replaces
/// only a store that has it.
inline constexpr const char* kOfflineStoreMark = "written_by_slict_offline";

/// Writes trajectory.tum / trajectory.kitti (final window estimates; loop-corrected when loop closure ran),
/// odometry.tum (the estimate when each scan was processed, as a live system would have published it),
/// keyframes.tum and keyframes.db (a keyframe store; pose-graph poses when loop closure ran), with loop
/// closure trajectory_uncorrected.tum (the final estimates without the keyframe corrections, in the first
/// odometry frame), map_points.ply, map_surfels.ply, map.vdb, map.slictmap, map_top.png (a top view of the
/// keyframes' points coloured by height, the trajectory and the loop edges), report.json, scans.csv (one line
/// per scan: state, solve and degeneracy figures) and, with ground truth, eval.json, eval_sim3.json and
/// eval.png / eval.svg (of trajectory.tum).
Result<OfflineSummary> write_outputs(const OfflineRequest& req, app::SystemOptions& options,
                                     const odometry::Estimator& estimator, const RunRecord& record);

}  // namespace slict::offline
