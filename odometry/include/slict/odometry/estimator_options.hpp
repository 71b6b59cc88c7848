#pragma once
// Options of the sliding-window estimator (METHOD.md steps 4-8). Defaults follow METHOD.md's reference
// values where it gives them.
#include "slict/interfaces/options.hpp"
#include "slict/interfaces/time.hpp"

namespace slict::odometry {

struct KeyframeOptions final : Options {
  double min_distance = 0.5;       // (ref) m to the nearest keyframes
  double min_angle_deg = 10.0;     // (ref) degrees to the nearest keyframes
  int neighbours = 5;              // (ref) nearest keyframes compared
  Duration max_interval = Duration::seconds(10.0);  // a keyframe at least this often while moving
  // Keyframes whose points stay in the odometry's own map (0: every keyframe). Beyond it one leaves the map
  // (its points subtracted, its cloud released; its pose stays and corrections still move it): the oldest
  // superseded one (a later keyframe was made within min_distance and min_angle_deg of it, as a revisit
  // makes them every max_interval), else the one farthest from the robot. So a long run's memory is bounded
  // by this, not by its length, and revisited places stay mapped. The map server keeps every keyframe.
  // slict_offline keeps every keyframe whatever this says: its loop closure and re-mapping need every cloud.
  int max_in_map = 1000;

  void describe(FieldVisitor& v) override;
};

struct InitOptions final : Options {
  Duration duration = Duration::milliseconds(300);  // IMU span that decides a static or moving start
  double static_gyro_max = 0.05;     // rad/s: larger mean or spread means a moving start
  double static_accel_max = 0.3;     // m/s^2: | |mean a| - g | and the spread of a
  // A static start keeps averaging while the IMU stays still, up to this long (the still span; 0 or
  // `duration`: only `duration`). Gravity's direction and the gyro bias come from the whole still span:
  // their errors fall as 1/sqrt(span), and along a direction the lidar cannot see (a featureless
  // corridor) the tilt error integrates twice into position. The scans of the span wait in memory (at
  // most 10 s: bounded by the IMU's and the lidar's clocks).
  Duration max_still_duration = Duration::seconds(5.0);
  // The still span ends at the first scan interval whose mean rate or specific force differs from the
  // mean so far by more than this many standard deviations of that interval's mean (from the IMU noise
  // densities), or whose samples spread beyond static_gyro_max / static_accel_max.
  double still_sigmas = 6.0;
  // A static start measures the IMU's white-noise densities from the spread of its still span (at rest the
  // samples hold nothing else; moving adds vibration, so the IMU is never quieter than this). A configured
  // gyro_noise or accel_noise below the measured one divided by this ratio cannot be right, and the
  // estimator uses the measured density instead (EstimatorStatistics says so). 0: off (the configuration
  // is used as given). The measurement's own error is a few per cent (1 / sqrt(6 (n - 1)) for n samples).
  double noise_floor_ratio = 1.5;
  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

struct EstimatorOptions final : Options {
  int scans_in_window = 3;           // scans whose states are optimised together
  int states_per_scan = 2;           // state instants per scan (METHOD.md: 2 to 8)
  int max_points_per_scan = 800;     // lidar factors per scan, after downsampling
  double downsample_voxel = 0.6;     // m, body-frame voxel grid that picks the factor points
  double min_point_range = 1.0;      // m, closer points are not used for factors
  int outer_iterations = 3;          // association + solve rounds per scan (METHOD.md step 7)
  int max_solver_iterations = 6;     // per round: with outer_iterations, the bound on the solve
  // Real-time option: a wall-clock cap on each round's solve, for a live system that must keep up.
  // 0 (the default, and every shipped configuration): off, so the result depends only on the data and
  // the configuration. When set, a loaded machine stops solves earlier and gives another trajectory.
  Duration max_solve_time;           // s per round; 0: off
  double lidar_sigma = 0.05;         // m, point-to-surfel standard deviation
  double huber = 0.3;                // m, robust-loss threshold of the point-to-surfel residual
  bool marginalize = true;           // prior from the oldest states (Schur complement); else drop them
  double bias_repropagate = 0.05;    // re-integrate a preintegration when its bias moved by this (rad/s or m/s^2)
  // Degenerate geometry (odometry/src/degeneracy.hpp). The window's lidar information on a rigid
  // translation (the Schur complement over rotation of sum score^2 J^T J) has three eigenvalues; each is
  // divided by the trace of the translation block, giving the share of the lidar's translation
  // information along that direction: 1/3 each in a scene that constrains every direction alike,
  // 0.0002-0.0035 along the simulated featureless corridor, at least 0.096 (urban_loop) and 0.21 (forest)
  // for the weakest direction of the other simulated scenes (config/README.md). A direction
  // whose share is below degeneracy_min_eigenvalue is degenerate: reported, and with degeneracy_remap the
  // lidar factors leave it to the IMU (their position Jacobians projected onto the other directions) and
  // the accelerometer bias along it is held at its last well-observed value.
  double degeneracy_min_eigenvalue = 0.02;
  bool degeneracy_remap = true;      // handle degenerate directions (else only report them)
  // While the last analysis found a degenerate direction, the association keeps every passing scale
  // (mapping::AssociationKeep::kAll, the paper's multi-scale factors) whatever map.association.keep says, until
  // an analysis finds none: in the simulated corridors the coarse scales hold the weak directions far better
  // (BENCHMARK.md "Every scale while degenerate"), while elsewhere the finest scale alone is the more accurate.
  bool degenerate_keep_all = true;
  // Gravity's direction in the map frame is estimated (two tilt angles, factors.hpp) with this prior
  // standard deviation at the start, in rad; 0: held along the map's -z. A static start takes the first
  // attitude from the mean specific force, so a horizontal accelerometer bias b tilts it (and the map made
  // from it) by b / g; once the body turns, gravity and the bias separate and the tilt is observable.
  double gravity_tilt_sigma = 0.0175;
  // Threads of the association and the map updates (0: all cores). The result does not depend on it: these
  // stages write disjoint slots. The Ceres solve stays on one thread, since Ceres sums cost and gradient per
  // thread in scheduling order and the run would no longer repeat bit for bit.
  int threads = 0;
  KeyframeOptions keyframes;
  InitOptions init;

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

}  // namespace slict::odometry
