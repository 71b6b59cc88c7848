#pragma once
// PointCloud2 and Imu messages (slict/msgs/ros_msgs.hpp) as bags carry them: the serialisation chosen by
// a topic's Encoding (ROS 1 here, CDR from slict/msgs/cdr.hpp), and the definition texts and MD5 sums
// bags store. Decoders check every length against the buffer and fail on short data.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/io/message_reader.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::io {

Result<msgs::PointCloud2Msg> decode_pointcloud2(std::span<const uint8_t> data, Encoding encoding);
Result<msgs::ImuMsg> decode_imu(std::span<const uint8_t> data, Encoding encoding);
std::vector<uint8_t> encode_pointcloud2(const msgs::PointCloud2Msg& msg, Encoding encoding);
std::vector<uint8_t> encode_imu(const msgs::ImuMsg& msg, Encoding encoding);

/// Full message definition texts, as rosbag and MCAP (ros2msg) store them.
const std::string& pointcloud2_definition_ros1();
const std::string& imu_definition_ros1();
const std::string& pointcloud2_definition_ros2();
const std::string& imu_definition_ros2();
/// MD5 sums ROS 1 connection headers carry.
inline constexpr const char* kPointCloud2Md5 = "1158d486dd51d683ce2f1be655c3c181";
inline constexpr const char* kImuMd5 = "6a62c6daae103f4ff57a132d6f95cec2";

}  // namespace slict::io
