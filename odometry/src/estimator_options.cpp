#include "slict/odometry/estimator_options.hpp"

namespace slict::odometry {

void KeyframeOptions::describe(FieldVisitor& v) {
  v.field("min_distance", min_distance, Range::non_negative(), "m to the nearest keyframes for a new keyframe");
  v.field("min_angle_deg", min_angle_deg, Range::closed(0, 180), "degrees to the nearest keyframes for a new keyframe");
  v.field("neighbours", neighbours, Range::closed(1, 100), "nearest keyframes compared");
  v.field("max_interval", max_interval, Range::closed(0.1, 1e6), "s: a keyframe at least this often while moving");
  v.field("max_in_map", max_in_map, Range::closed(0, 100000000),
          "keyframes whose points stay in the odometry's map; beyond it the oldest superseded one (a later keyframe "
          "was made close to it) leaves, else the farthest from the robot (0: every keyframe)");
}

void InitOptions::describe(FieldVisitor& v) {
  v.field("duration", duration, Range::closed(0.01, 10.0), "s of IMU that decide a static or moving start (a moving start averages them)");
  v.field("static_gyro_max", static_gyro_max, Range::positive(), "rad/s: beyond this the start is moving");
  v.field("static_accel_max", static_accel_max, Range::positive(), "m/s^2: beyond this the start is moving");
  v.field("max_still_duration", max_still_duration, Range::closed(0.0, 10.0),
          "s: a static start averages gravity and gyro bias while the IMU stays still, up to this long");
  v.field("still_sigmas", still_sigmas, Range::closed(1.0, 1000.0),
          "a scan interval whose mean IMU reading moves this many noise sigmas ends the still span");
  v.field("noise_floor_ratio", noise_floor_ratio, Range::closed(0.0, 100.0),
          "a static start measures the IMU's white noise; a configured density below the measured one over "
          "this ratio is replaced by the measured (0: off)");
}

Status InitOptions::validate() const {
  if (max_still_duration > Duration::seconds(0.0) && max_still_duration < duration) {
    return make_error(ErrorCode::kInvalidArgument,
                      "max_still_duration must be 0 or at least duration");
  }
  if (noise_floor_ratio > 0.0 && noise_floor_ratio < 1.0) {
    return make_error(ErrorCode::kInvalidArgument,
                      "noise_floor_ratio must be 0 (off) or at least 1 (a ratio below 1 would replace densities "
                      "larger than the measured ones)");
  }
  return ok_status();
}

void EstimatorOptions::describe(FieldVisitor& v) {
  v.field("scans_in_window", scans_in_window, Range::closed(1, 20), "scans whose states are optimised together");
  v.field("states_per_scan", states_per_scan, Range::closed(1, 8), "state instants per scan");
  v.field("max_points_per_scan", max_points_per_scan, Range::closed(10, 100000), "lidar factors per scan");
  v.field("downsample_voxel", downsample_voxel, Range::positive(), "m, voxel grid that picks factor points");
  v.field("min_point_range", min_point_range, Range::non_negative(), "m, closer points make no factors");
  v.field("outer_iterations", outer_iterations, Range::closed(1, 10), "association + solve rounds per scan");
  v.field("max_solver_iterations", max_solver_iterations, Range::closed(1, 100), "solver iterations per round");
  v.field("max_solve_time", max_solve_time, Range::closed(0.0, 10.0),
          "real-time option: s, wall-clock cap of each round's solve; the result then depends on the machine's "
          "load (0: off, the solve is bounded by the iterations only)");
  v.field("lidar_sigma", lidar_sigma, Range::positive(), "m, point-to-surfel standard deviation");
  v.field("huber", huber, Range::positive(), "m, Huber threshold of point-to-surfel residuals");
  v.field("marginalize", marginalize, "turn the oldest states into a prior (else drop them)");
  v.field("bias_repropagate", bias_repropagate, Range::positive(), "bias change that triggers re-integration");
  v.field("degeneracy_min_eigenvalue", degeneracy_min_eigenvalue, Range::closed(0, 1),
          "a translation direction whose share of the window's lidar translation information (normalised "
          "eigenvalue; 1/3 each when all are alike) is below this is degenerate");
  v.field("degeneracy_remap", degeneracy_remap,
          "degenerate directions are left to the IMU (lidar factors projected off them, accelerometer bias held "
          "along them); else only reported");
  v.field("degenerate_keep_all", degenerate_keep_all,
          "while the window's last analysis found a degenerate direction, associate every passing scale "
          "(map.association.keep: all) instead of the configured keep");
  v.field("gravity_tilt_sigma", gravity_tilt_sigma, Range::closed(0.0, 0.5),
          "rad, prior standard deviation of gravity's direction in the map frame at the start, which is then "
          "estimated (0: gravity held along the map's -z)");
  v.field("threads", threads, Range::closed(0, 256), "threads of the association and the map updates (0: all cores; the solve uses one)");
  v.group("keyframes", keyframes, "keyframe selection");
  v.group("init", init, "initialisation");
}

Status EstimatorOptions::validate() const {
  if (scans_in_window < 1) return make_error(ErrorCode::kInvalidArgument, "scans_in_window must be at least 1");
  if (max_solve_time > Duration() && max_solve_time < Duration::milliseconds(1)) {
    return make_error(ErrorCode::kInvalidArgument, "max_solve_time must be 0 (off) or at least 0.001 s");
  }
  return ok_status();
}

}  // namespace slict::odometry
