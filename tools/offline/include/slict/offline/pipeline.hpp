#pragma once
// The offline pipeline behind slict_offline: a recorded dataset through synchronisation, the odometry
// and its surfel map, in one process, with the outputs a user expects in the output folder.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "slict/app/system_options.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/interfaces/pose.hpp"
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
  std::string mcap;                        // also write the run as MCAP (ROS 2 messages); empty: no
};

/// What loop closure did in a run (all zero when it was disabled).
struct LoopSummary {
  struct Loop {                            // an accepted loop
    uint64_t query_id = 0, match_id = 0;   // keyframe ids (the new keyframe, the revisited one)
    Time query_stamp, match_stamp;
    Pose T_match_query;                    // the measured relative pose (ICP), body frames
    double fitness = 0;                    // m
    double inlier_ratio = 0;
    double translation_observability = 0;  // lambda_min / lambda_max of the ICP translation information
  };
  bool enabled = false;
  size_t keyframes = 0;                    // given to the loop closer
  size_t searched = 0;                     // keyframes searched for a loop (not in a cooldown)
  size_t found = 0;                        // keyframes with at least one loop candidate
  size_t registrations = 0;                // candidates registered by ICP
  size_t accepted = 0;                     // loops accepted (edges kept in the pose graph)
  size_t rejected = 0;                     // keyframes with candidates and no accepted loop
  std::vector<std::pair<std::string, size_t>> rejection_reasons;  // reason (numbers as ranges), candidates; most first
  std::vector<Loop> loops;
  size_t corrections = 0;                  // corrections applied to the odometry
  size_t keyframes_moved = 0;              // over all corrections
  double max_correction_m = 0;             // the largest keyframe correction applied
  double max_correction_deg = 0;
  double search_s = 0;                     // candidate search, submaps and ICP, in total
  double pose_graph_s = 0;                 // pose-graph solves, in total
  double map_update_s = 0;                 // moving keyframes in the odometry's map, in total
  double window_shift_s = 0;               // moving the window and the prior, in total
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
  double ate_rmse_m = 0;                   // SE(3)-aligned (of the loop-corrected trajectory when loop closure ran)
  double ate_rmse_sim3_m = 0;
  double rpe_frame_m = 0;                  // per-frame translation RMSE
  size_t degenerate_scans = 0;
  bool degeneracy_handled = false;         // odometry.degeneracy_remap: the IMU carried those directions
  bool initialized = false;                // the odometry had IMU data to start from
  double init_span_s = 0;                  // IMU averaged by the initialisation
  bool static_start = false;
  // A configured IMU white noise the static start's samples contradicted (InitOptions::noise_floor_ratio),
  // one line each: what was measured and what is used.
  std::vector<std::string> noise_warnings;
  LoopSummary loop;
  std::string eval_error;                  // why the evaluation failed (the run's other outputs are written)
  std::string report_path;
};

/// Runs everything; errors name what failed (config key, dataset, output folder).
Result<OfflineSummary> run_offline(const OfflineRequest& request);

}  // namespace slict::offline
