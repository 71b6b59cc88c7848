#pragma once
// Analytic test scenes for the loop tests: planes, boxes and vertical cylinders, sampled like a spinning
// lidar (rings x azimuth steps, nearest hit per ray, optional Gaussian range noise). Everything is
// deterministic (seeded) so the tests are repeatable.
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/loop/cloud_ops.hpp"

namespace slict::loop::test {

struct Plane {
  Eigen::Vector3d n;  // unit normal
  double d;           // n . x = d
};

/// An axis-aligned box, solid: rays from outside hit its faces.
struct Box {
  Eigen::Vector3d lo, hi;
};

/// A vertical cylinder (infinite in z, clipped to [z_lo, z_hi]).
struct Cylinder {
  Eigen::Vector2d center;
  double radius;
  double z_lo, z_hi;
};

struct Scene {
  std::vector<Plane> planes;
  std::vector<Box> boxes;
  std::vector<Cylinder> cylinders;
  /// Nearest hit distance along the unit ray o + t d, t in (0, max_t]; negative when none.
  double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_t) const;
};

/// Defaults like a Velodyne HDL-32E: 32 rings over -30.67..+10.67 deg, 0.4 deg azimuth steps.
struct LidarModel {
  int rings = 32;
  double min_elevation_deg = -30.67;
  double max_elevation_deg = 10.67;
  int azimuth_steps = 900;
  double max_range = 60.0;
  double range_noise = 0.0;  // m, standard deviation
};

/// The hits of every ray from a sensor at T_world_sensor, in the sensor frame.
Points scan(const Scene& scene, const Pose& T_world_sensor, const LidarModel& lidar, uint32_t seed = 1);

/// A walled yard (40 x 30 m, walls 6 m high) with the ground, boxes and columns at irregular places: every
/// degree of freedom of a registration is constrained.
Scene courtyard();
/// A straight corridor along x (walls at y = +-2, floor and ceiling), open at both ends: translation
/// along x is unobservable.
Scene corridor();

/// The points as a PointCloud (float coordinates, no time or ring), as a keyframe carries its cloud.
std::shared_ptr<const PointCloud> to_cloud(const Points& points);

/// Pose from yaw (rad) and position.
Pose yaw_pose(double yaw, const Eigen::Vector3d& p);
/// Rotation angle (deg) and translation (m) of T_a^-1 T_b.
double rotation_error_deg(const Pose& a, const Pose& b);
double translation_error(const Pose& a, const Pose& b);

}  // namespace slict::loop::test
