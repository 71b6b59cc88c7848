#pragma once
// Private to slict_io: the ROS 1 serialisation of PointCloud2 and Imu (ros_msgs_ros1.cpp), one half of
// the Encoding dispatch in msg_encoding.cpp (the CDR half is slict/msgs/cdr.hpp).
#include <cstdint>
#include <span>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::io::detail {

Result<msgs::PointCloud2Msg> decode_pointcloud2_ros1(std::span<const uint8_t> data);
Result<msgs::ImuMsg> decode_imu_ros1(std::span<const uint8_t> data);
std::vector<uint8_t> encode_pointcloud2_ros1(const msgs::PointCloud2Msg& msg);
std::vector<uint8_t> encode_imu_ros1(const msgs::ImuMsg& msg);

}  // namespace slict::io::detail
