#pragma once
// The core data types every module shares. Frames are in the names (ARCHITECTURE.md).
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/correction.hpp"
#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/time.hpp"

namespace slict {

struct StampedPose {
  Time stamp;
  Pose pose;
};

/// One lidar return. Coordinates in the frame of the cloud that holds it.
struct Point {
  float x = 0, y = 0, z = 0;
  float intensity = 0;
  /// Time of this return relative to the cloud's stamp, in nanoseconds (may be negative when the
  /// cloud is stamped at the end of the sweep). Covers +-2.1 s.
  int32_t dt_ns = 0;
  /// Laser ring (row) index; kNoRing when the sensor has none.
  uint16_t ring = kNoRing;
  /// Which lidar measured it (index into the configuration's lidar list).
  uint8_t lidar_id = 0;

  static constexpr uint16_t kNoRing = std::numeric_limits<uint16_t>::max();

  Eigen::Vector3f xyz() const { return {x, y, z}; }
  Eigen::Vector3d xyz_d() const { return {double(x), double(y), double(z)}; }
};

/// A scan: points with per-point time offsets from `stamp`. The frame is named by the owner
/// (a lidar frame straight from a driver, or the body frame after extrinsics).
struct PointCloud {
  Time stamp;
  std::string frame_id;
  std::vector<Point> points;

  size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  Time point_time(size_t i) const { return stamp + Duration::nanoseconds(points[i].dt_ns); }
};

/// One IMU measurement in the IMU's frame: angular rate (rad/s) and specific force (m/s^2, gravity
/// included: +9.81 up when level and still).
struct ImuSample {
  Time stamp;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
};

/// A keyframe: the state the odometry chose to keep, with its deskewed cloud in the body frame. As the odometry
/// emits it (odometry::KeyframeSink, tagged by odometry::OdometryEpochs), T_world_body is its pose in the odometry
/// frame `frame.epoch` at the time it was made (correction.hpp); elsewhere (a store, a corrected list) the
/// owner says which world it is in.
struct Keyframe {
  uint64_t id = 0;
  Time stamp;
  Pose T_world_body;
  std::shared_ptr<const PointCloud> cloud_body;  // deskewed to `stamp`, body frame
  uint32_t robot_id = 0;
  OdometryFrame frame{};
};

/// A surfel summary of a voxel: first and second moments plus the derived plane.
struct Surfel {
  int depth = 0;                      // 0 = leaf of size leaf, depth d has size 2^d * leaf
  uint32_t count = 0;                 // N
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();    // mu = S / N (world frame)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); // eigenvector of the smallest eigenvalue
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  // lambda0 <= lambda1 <= lambda2
  double planarity = 0;               // rho = 2 (l1 - l0) / (l0 + l1 + l2)
};

}  // namespace slict
