#pragma once
// The offline pipeline behind slict_offline: a recorded dataset through synchronisation, the odometry
// and its surfel map, in one process, with the outputs a user expects in the output folder.
#include <string>
#include <vector>

#include "slict/app/system_options.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/odometry/estimator.hpp"

namespace slict::offline {

struct OfflineRequest {
  std::string config_path;                 // YAML (SystemOptions)
  std::string input;                       // any dataset io::open_sensor_source reads
  std::string out_dir;
  std::string ground_truth;                // TUM file; empty: no evaluation
  std::vector<OptionOverride> overrides;   // --set key=value
  bool progress = true;                    // progress bar on stderr
  bool write_map = true;                   // PLY/VDB exports of the map
  size_t max_scans = 0;                    // stop after this many scans (0: all)
};

struct OfflineSummary {
  size_t scans = 0;
  size_t keyframes = 0;
  double data_duration_s = 0;
  double processing_s = 0;
  double real_time_factor = 0;             // processing / data duration
  double processing_cpu_s = 0;             // CPU time of all threads: the load-independent cost
  double cpu_real_time_factor = 0;         // processing_cpu_s / data duration
  bool evaluated = false;
  double ate_rmse_m = 0;                   // SE(3)-aligned
  double ate_rmse_sim3_m = 0;
  double rpe_frame_m = 0;                  // per-frame translation RMSE
  size_t degenerate_scans = 0;
  std::string eval_error;                  // why the evaluation failed (the run's other outputs are written)
  std::string report_path;
};

/// Runs everything; errors name what failed (config key, dataset, output folder).
Result<OfflineSummary> run_offline(const OfflineRequest& request);

}  // namespace slict::offline
