#pragma once
// The ROS message types slict reads and writes, as plain structs, and their type names. The wire
// formats: CDR (ROS 2, DDS) in cdr.hpp beside this file; ROS 1 and the bag definition texts in
// tools/io (slict/io/msg_encoding.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include "slict/interfaces/time.hpp"

namespace slict::msgs {

struct HeaderMsg {
  uint32_t seq = 0;  // ROS 1 only
  Time stamp;
  std::string frame_id;
};

struct PointFieldMsg {
  enum : uint8_t { kInt8 = 1, kUint8 = 2, kInt16 = 3, kUint16 = 4, kInt32 = 5, kUint32 = 6, kFloat32 = 7, kFloat64 = 8 };
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype = 0;
  uint32_t count = 1;
};

struct PointCloud2Msg {
  HeaderMsg header;
  uint32_t height = 1;
  uint32_t width = 0;
  std::vector<PointFieldMsg> fields;
  bool is_bigendian = false;
  uint32_t point_step = 0;
  uint32_t row_step = 0;
  std::vector<uint8_t> data;
  bool is_dense = false;
};

struct ImuMsg {
  HeaderMsg header;
  double orientation[4] = {0, 0, 0, 1};  // x y z w
  double orientation_covariance[9] = {};
  double angular_velocity[3] = {};
  double angular_velocity_covariance[9] = {};
  double linear_acceleration[3] = {};
  double linear_acceleration_covariance[9] = {};
};

inline constexpr const char* kPointCloud2Ros1 = "sensor_msgs/PointCloud2";
inline constexpr const char* kImuRos1 = "sensor_msgs/Imu";
inline constexpr const char* kPointCloud2Ros2 = "sensor_msgs/msg/PointCloud2";
inline constexpr const char* kImuRos2 = "sensor_msgs/msg/Imu";

/// True for "sensor_msgs/PointCloud2" and "sensor_msgs/msg/PointCloud2".
bool is_pointcloud2_type(const std::string& type);
bool is_imu_type(const std::string& type);

}  // namespace slict::msgs
