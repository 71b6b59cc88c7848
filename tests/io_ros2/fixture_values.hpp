#pragma once
// The synthetic messages of the ROS 2 bag tests; fixture_values.js holds the same formulas for the npm
// tools, so bags written on either side can be checked against these values.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "slict/interfaces/time.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::io::test {

inline constexpr int64_t kBaseNs = 1700000000123456789;
inline constexpr int kImuCount = 200;
inline constexpr int kCloudCount = 20;
inline constexpr uint32_t kPointStep = 18;

inline Time imu_log_time(int i) { return Time::from_ns(kBaseNs + int64_t{i} * 5000000); }
inline Time cloud_log_time(int j) { return Time::from_ns(kBaseNs + int64_t{j} * 50000000 + 2500000); }

inline msgs::ImuMsg imu_message(int i) {
  const double di = static_cast<double>(i);
  msgs::ImuMsg m;
  m.header.stamp = imu_log_time(i) - Duration::nanoseconds(1000);
  m.header.frame_id = "imu_link";
  m.orientation[0] = 0.125;
  m.orientation[1] = -0.25;
  m.orientation[2] = 0.5 + di / 1024;
  m.orientation[3] = 0.75;
  m.angular_velocity[0] = di / 128;
  m.angular_velocity[1] = -di / 64;
  m.angular_velocity[2] = 0.5;
  m.linear_acceleration[0] = 0.125;
  m.linear_acceleration[1] = 0.25;
  m.linear_acceleration[2] = 9.75 + di / 1024;
  for (int k = 0; k < 9; ++k) {
    const double dk = static_cast<double>(k);
    m.orientation_covariance[k] = dk / 64 + di;
    m.angular_velocity_covariance[k] = -dk;
    m.linear_acceleration_covariance[k] = dk * dk * 0.5;
  }
  return m;
}

inline uint32_t cloud_width(int j) { return static_cast<uint32_t>(16 + j); }

inline msgs::PointCloud2Msg cloud_message(int j) {
  msgs::PointCloud2Msg m;
  m.header.stamp = cloud_log_time(j) - Duration::nanoseconds(7);
  m.header.frame_id = "velodyne";
  m.height = 1;
  m.width = cloud_width(j);
  m.fields = {{"x", 0, msgs::PointFieldMsg::kFloat32, 1},
              {"y", 4, msgs::PointFieldMsg::kFloat32, 1},
              {"z", 8, msgs::PointFieldMsg::kFloat32, 1},
              {"intensity", 12, msgs::PointFieldMsg::kFloat32, 1},
              {"ring", 16, msgs::PointFieldMsg::kUint16, 1}};
  m.is_bigendian = false;
  m.point_step = kPointStep;
  m.row_step = m.width * kPointStep;
  m.is_dense = true;
  m.data.resize(m.row_step);
  for (uint32_t k = 0; k < m.width; ++k) {
    const float fk = static_cast<float>(k);
    const float values[4] = {static_cast<float>(j) + 0.25f * fk, -fk, 0.5f * static_cast<float>(j),
                             static_cast<float>(k % 7)};
    const auto ring = static_cast<uint16_t>(k % 16);
    std::memcpy(m.data.data() + k * kPointStep, values, sizeof(values));
    std::memcpy(m.data.data() + k * kPointStep + 16, &ring, sizeof(ring));
  }
  return m;
}

/// One fixture message: topic, index within its topic, log time.
struct FixtureMessage {
  std::string topic;  // "/imu" or "/points"
  int index = 0;
  Time log_time;
};

/// Every fixture message in log-time order (the two topics never share a time).
inline std::vector<FixtureMessage> all_messages() {
  std::vector<FixtureMessage> out;
  int i = 0;
  int j = 0;
  while (i < kImuCount || j < kCloudCount) {
    if (j >= kCloudCount || (i < kImuCount && imu_log_time(i) < cloud_log_time(j))) {
      out.push_back({"/imu", i, imu_log_time(i)});
      ++i;
    } else {
      out.push_back({"/points", j, cloud_log_time(j)});
      ++j;
    }
  }
  return out;
}

inline bool same_header(const msgs::HeaderMsg& a, const msgs::HeaderMsg& b) {
  return a.stamp == b.stamp && a.frame_id == b.frame_id;
}

inline bool same_imu(const msgs::ImuMsg& a, const msgs::ImuMsg& b) {
  auto eq = [](const double* x, const double* y, int n) { return std::memcmp(x, y, sizeof(double) * static_cast<size_t>(n)) == 0; };
  return same_header(a.header, b.header) && eq(a.orientation, b.orientation, 4) &&
         eq(a.orientation_covariance, b.orientation_covariance, 9) && eq(a.angular_velocity, b.angular_velocity, 3) &&
         eq(a.angular_velocity_covariance, b.angular_velocity_covariance, 9) &&
         eq(a.linear_acceleration, b.linear_acceleration, 3) &&
         eq(a.linear_acceleration_covariance, b.linear_acceleration_covariance, 9);
}

inline bool same_cloud(const msgs::PointCloud2Msg& a, const msgs::PointCloud2Msg& b) {
  if (a.fields.size() != b.fields.size()) return false;
  for (size_t f = 0; f < a.fields.size(); ++f) {
    const msgs::PointFieldMsg& x = a.fields[f];
    const msgs::PointFieldMsg& y = b.fields[f];
    if (x.name != y.name || x.offset != y.offset || x.datatype != y.datatype || x.count != y.count) return false;
  }
  return same_header(a.header, b.header) && a.height == b.height && a.width == b.width &&
         a.is_bigendian == b.is_bigendian && a.point_step == b.point_step && a.row_step == b.row_step &&
         a.data == b.data && a.is_dense == b.is_dense;
}

}  // namespace slict::io::test
