#pragma once
// Keyframes from the simulator with exact poses: what a perfect odometry would emit (a sweep deskewed with the
// true trajectory), and the scan of a body standing still at a chosen pose (a robot that has just started).
// For tests and benchmarks of map building, loop closure and relocalisation against ground truth.
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/sim/lidar.hpp"
#include "slict/sim/scenario.hpp"
#include "slict/sim/trajectory.hpp"
#include "slict/sim/world.hpp"

namespace slict::sim {

/// A trajectory that holds T_world_body from `origin` on (a uniform spline with equal control points).
Trajectory standing_trajectory(const Pose& T_world_body, Time origin);

/// One sweep of `lidar` from a body standing at T_world_body, in the body frame; `seed` draws the noise and
/// dropouts. cloud.stamp is `stamp`, and every point's dt_ns is its firing time within the sweep.
PointCloud standing_scan(const World& world, const SimLidarOptions& lidar, const Pose& T_world_body, Time stamp,
                         uint64_t seed);

/// Sweep `index` of lidar `lidar` of `sim`, every point moved with the true trajectory into the body frame at
/// the sweep start: a keyframe with id `id`, stamped at the sweep start, at its true pose.
Keyframe true_keyframe(const Simulation& sim, size_t lidar, int64_t index, uint64_t id);

/// true_keyframe() of lidar 0 for the first sweep and then whenever the body has moved `spacing` m (straight
/// line) from the last keyframe; ids 0, 1, ... A map as a perfect odometry would build it.
std::vector<Keyframe> true_keyframes(const Simulation& sim, double spacing);

/// Random start poses (deterministic for `seed`): yaw uniform, roll and pitch uniform in +-tilt_deg, and the
/// body at least `clearance` m from every surface of the world (ground excluded: the height is given).
struct StartPoseOptions {
  size_t count = 20;
  double tilt_deg = 2.0;
  double clearance = 0.5;  // m
  uint64_t seed = 1;
};

/// Near the path: a keyframe drawn at random, moved horizontally by up to `offset` m (uniform in a disc), at
/// the keyframe's height above the ground.
std::vector<Pose> starts_near(const World& world, const std::vector<Keyframe>& keyframes, double offset,
                              const StartPoseOptions& options);

/// Away from the path: uniform in `region` (x, y), at least `min_distance` m from every keyframe position,
/// `height` m above the ground. Gives fewer than options.count poses when 1000 draws per pose find none.
std::vector<Pose> starts_away(const World& world, const std::vector<Keyframe>& keyframes,
                              const Eigen::AlignedBox2d& region, double min_distance, double height,
                              const StartPoseOptions& options);

}  // namespace slict::sim
