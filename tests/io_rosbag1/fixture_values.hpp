#pragma once
// The fixture bag's messages as formulas of their index: the same as rosbag_fixture.py (the
// independent python3-rosbag writer and checker), so either side can write and the other check.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "slict/interfaces/time.hpp"
#include "slict/msgs/ros_msgs.hpp"

// Python negates the integer index before converting it (-0 is 0), except where it writes -float(i):
// the C++ formulas keep the same signs of zero so the bytes agree.
namespace slict::io::fixture {

inline constexpr int64_t kBaseNs = 1700000000LL * 1000000000LL + 123456789LL;
inline constexpr int kNumImu = 200;
inline constexpr int64_t kImuPeriodNs = 5000000;
inline constexpr int64_t kImuLogDelayNs = 250000;
inline constexpr int kNumCloud = 20;
inline constexpr int64_t kCloudPeriodNs = 100000000;
inline constexpr int64_t kCloudLogDelayNs = 2000000;
inline constexpr uint32_t kPointStep = 24;

inline Time imu_stamp(int i) { return Time::from_ns(kBaseNs + i * kImuPeriodNs); }
inline Time imu_log_time(int i) { return imu_stamp(i) + Duration::nanoseconds(kImuLogDelayNs); }
inline Time cloud_stamp(int j) { return Time::from_ns(kBaseNs + j * kCloudPeriodNs); }
inline Time cloud_log_time(int j) { return cloud_stamp(j) + Duration::nanoseconds(kCloudLogDelayNs); }

inline msgs::ImuMsg make_imu(int i) {
  const double d = static_cast<double>(i);
  msgs::ImuMsg m;
  m.header.seq = static_cast<uint32_t>(i);
  m.header.stamp = imu_stamp(i);
  m.header.frame_id = "imu_link";
  const double orientation[4] = {d / 1024.0, (0.0 - d) / 2048.0, 0.25, 0.5};
  const double angular_velocity[3] = {d * 0.5, (0.0 - d) * 0.25, 1.0 + d};
  const double linear_acceleration[3] = {9.8125, d * 0.125, -d};
  std::memcpy(m.orientation, orientation, sizeof(orientation));
  std::memcpy(m.angular_velocity, angular_velocity, sizeof(angular_velocity));
  std::memcpy(m.linear_acceleration, linear_acceleration, sizeof(linear_acceleration));
  for (int k = 0; k < 9; ++k) {
    const double dk = static_cast<double>(k);
    m.orientation_covariance[k] = dk * 0.5 + d;
    m.angular_velocity_covariance[k] = dk * 0.25 - d;
    m.linear_acceleration_covariance[k] = dk * 2.0 + d * 0.5;
  }
  return m;
}

/// x y z intensity (float32), ring (uint16), 2 pad bytes, t (float32), little-endian.
inline void put_point(std::vector<uint8_t>& data, int j, int p) {
  const double dp = static_cast<double>(p);
  const float xyzi[4] = {static_cast<float>(j + dp * 0.25), static_cast<float>((0.0 - dp) * 0.5), 1.5f,
                         static_cast<float>(p % 256)};
  const auto ring = static_cast<uint16_t>(p % 16);
  const auto t = static_cast<float>(dp * 1e-4);
  uint8_t bytes[kPointStep] = {};
  std::memcpy(bytes, xyzi, 16);
  std::memcpy(bytes + 16, &ring, 2);
  std::memcpy(bytes + 20, &t, 4);
  data.insert(data.end(), bytes, bytes + kPointStep);
}

inline msgs::PointCloud2Msg make_cloud(int j) {
  msgs::PointCloud2Msg m;
  m.header.seq = static_cast<uint32_t>(j);
  m.header.stamp = cloud_stamp(j);
  m.header.frame_id = "velodyne";
  m.height = 1;
  m.width = static_cast<uint32_t>(64 + j);
  m.fields = {{"x", 0, msgs::PointFieldMsg::kFloat32, 1},         {"y", 4, msgs::PointFieldMsg::kFloat32, 1},
              {"z", 8, msgs::PointFieldMsg::kFloat32, 1},         {"intensity", 12, msgs::PointFieldMsg::kFloat32, 1},
              {"ring", 16, msgs::PointFieldMsg::kUint16, 1},      {"t", 20, msgs::PointFieldMsg::kFloat32, 1}};
  m.is_bigendian = false;
  m.point_step = kPointStep;
  m.row_step = kPointStep * m.width;
  for (int p = 0; p < static_cast<int>(m.width); ++p) put_point(m.data, j, p);
  m.is_dense = true;
  return m;
}

}  // namespace slict::io::fixture
