#pragma once
// The sliding-window lidar-inertial estimator (METHOD.md steps 2-8): for every synchronised scan bundle,
// new states from IMU preintegration, association of the window's points with the multi-scale surfel map,
// a Ceres solve of IMU and continuous-time point-to-surfel factors with re-association between rounds,
// marginalisation of the oldest scan's states into a prior, and keyframes inserted into the surfel map.
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/mapping/surfel_map.hpp"
#include "slict/odometry/estimator_options.hpp"
#include "slict/odometry/preintegration.hpp"
#include "slict/odometry/state.hpp"
#include "slict/odometry/sync.hpp"
#include "slict/odometry/world_correction.hpp"

namespace slict::odometry {

/// Where keyframes go (the odometry's own map is updated by the estimator itself; a sink forwards them
/// to a keyframe store, a loop closer, or a DDS publisher).
class KeyframeSink {
 public:
  virtual ~KeyframeSink() = default;
  virtual void on_keyframe(const Keyframe& keyframe) = 0;
};

/// Time of each stage of one scan, in seconds (wall clock, or CPU time of the whole process: the
/// association and map threads included, and independent of how loaded the machine is).
struct StageTimes {
  double propagate = 0;
  double deskew = 0;      // points to the world frame for association
  double associate = 0;
  double solve = 0;
  double marginalize = 0;
  double map_update = 0;
  double total = 0;
};

struct ScanReport {
  uint64_t index = 0;
  NavState state;                  // the newest state (end of the scan), after the solve
  StageTimes times;                // wall clock
  StageTimes cpu_times;            // process CPU time
  size_t factor_points = 0;        // points selected for factors in this scan
  size_t associated = 0;           // window points with a surfel match in the last round
  std::vector<size_t> associations_per_depth;  // last round, index = depth
  int solver_iterations = 0;
  double final_cost = 0;
  // Degenerate geometry (odometry/src/degeneracy.hpp, EstimatorOptions::degeneracy_min_eigenvalue), from the
  // last round of the solve: the eigenvalues of the window's lidar information on a rigid translation,
  // each as its share of the total (1/3 each when every direction is constrained alike).
  bool degenerate = false;
  int degenerate_directions = 0;   // translation directions left to the IMU (0 to 3)
  Eigen::Vector3d degenerate_direction = Eigen::Vector3d::Zero();  // weakest translation direction (world)
  double min_translation_information = 0;   // share along the weakest direction
  Eigen::Vector3d translation_information = Eigen::Vector3d::Zero();  // shares, ascending
  bool keyframe = false;           // a keyframe was made (from the scan that left the window)
  bool initialising = false;       // buffered for initialisation; no state yet
  bool skipped = false;            // no IMU across the scan: no state was made for it (`state` is empty)
};

struct EstimatorStatistics {
  uint64_t scans = 0;
  uint64_t keyframes = 0;
  uint64_t keyframes_evicted = 0;  // left the map (keyframes.max_in_map): pose kept, cloud released
  uint64_t degenerate_scans = 0;
  uint64_t imu_gap_scans = 0;
  uint64_t skipped_scans = 0;      // scans without usable IMU
  bool initialized = false;        // a first state exists (there was IMU data)
  bool static_start = false;
  double init_span_s = 0;          // s of IMU averaged by the initialisation (the still span if static)
  // The white-noise densities a static start measured (0: not measured) and those the estimator uses: the
  // configured ones, or a measured one where the configured is below it by more than
  // InitOptions::noise_floor_ratio (then *_noise_raised).
  double gyro_noise_at_rest = 0, accel_noise_at_rest = 0;
  double gyro_noise_used = 0, accel_noise_used = 0;
  bool gyro_noise_raised = false, accel_noise_raised = false;
  StageTimes total_times;
  StageTimes total_cpu_times;
  std::vector<uint64_t> associations_per_depth;
  // Association and map updates run on at most `threads` threads (EstimatorOptions::threads; the Ceres
  // solve runs on one); threads_used counts the distinct threads that did so far.
  int threads = 0;
  int threads_used = 0;
};

class Estimator {
 public:
  static Result<std::unique_ptr<Estimator>> create(const EstimatorOptions& options,
                                                   const mapping::SurfelMapOptions& map_options,
                                                   const ImuNoise& noise, double gravity);
  ~Estimator();

  /// Processes one bundle and returns the reports of the scans it completed, in order: none while the
  /// scan is buffered for initialisation (a static start averages its whole still span), then those of
  /// every buffered scan, and one per scan after that. Errors only for misuse (bundles out of order);
  /// bad data is reported.
  Result<std::vector<ScanReport>> process(const ScanBundle& bundle);
  /// End of data: scans still buffered for initialisation are processed from the IMU there is (their
  /// reports are returned), and every state still in the window is final.
  Result<std::vector<ScanReport>> finish();

  /// States that left the window (final estimates), oldest first, and then those of finish().
  const std::vector<NavState>& final_states() const;
  /// The latest estimate of each scan's end state, as reported when the scan was processed.
  const std::vector<NavState>& latest_states() const;
  /// Every final state so far, those forgotten included.
  size_t final_state_count() const;
  /// Drops the states final_states() and latest_states() hold (they then hold what comes after), for a
  /// caller that took them as they came (every scan's report has its state): a run of hours otherwise keeps
  /// two states per scan. final_state_count() goes on counting.
  void forget_states();
  const mapping::SurfelMap& map() const;
  const std::vector<Keyframe>& keyframes() const;
  const EstimatorStatistics& statistics() const;
  void set_keyframe_sink(KeyframeSink* sink);

  /// Applies loop-closure corrections (world_correction.hpp) between two process() calls, not from a
  /// KeyframeSink: every listed keyframe whose pose changed moves in the surfel map (subtract at the old
  /// pose, add at the new one; nothing is rebuilt) and takes its new pose in keyframes(); then the window
  /// states (poses and velocities) and the marginalisation prior move by the correction of the newest
  /// moved keyframe (restricted by options.shift). final_states() and latest_states() already given out
  /// keep the frame they were computed in. Bad ids are errors and change nothing.
  Result<CorrectionOutcome> apply_keyframe_corrections(const std::vector<KeyframePose>& poses,
                                                       const CorrectionOptions& options = {});

 private:
  struct Impl;
  explicit Estimator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slict::odometry
