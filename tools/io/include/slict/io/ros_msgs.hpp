#pragma once
// The ROS message types slict reads and writes, as plain structs, with their ROS 1 and CDR
// (ROS 2) serialisations. Decoders check every length against the buffer and fail on short data.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/io/message_reader.hpp"

namespace slict::io {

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

Result<PointCloud2Msg> decode_pointcloud2(std::span<const uint8_t> data, Encoding encoding);
Result<ImuMsg> decode_imu(std::span<const uint8_t> data, Encoding encoding);
std::vector<uint8_t> encode_pointcloud2(const PointCloud2Msg& msg, Encoding encoding);
std::vector<uint8_t> encode_imu(const ImuMsg& msg, Encoding encoding);

/// Full message definition texts, as rosbag and MCAP (ros2msg) store them.
const std::string& pointcloud2_definition_ros1();
const std::string& imu_definition_ros1();
const std::string& pointcloud2_definition_ros2();
const std::string& imu_definition_ros2();
/// MD5 sums ROS 1 connection headers carry.
inline constexpr const char* kPointCloud2Md5 = "1158d486dd51d683ce2f1be655c3c181";
inline constexpr const char* kImuMd5 = "6a62c6daae103f4ff57a132d6f95cec2";

}  // namespace slict::io
