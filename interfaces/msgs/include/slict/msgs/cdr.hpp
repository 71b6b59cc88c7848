#pragma once
// sensor_msgs/msg/PointCloud2 and sensor_msgs/msg/Imu in plain CDR (XCDR1), as ROS 2 (rmw_cyclonedds,
// rosbag2) puts them on the wire and in bags: a body starts with the 4-byte encapsulation header.
// Decoders take either byte order, check every length against the buffer and fail on short data
// naming the byte offset; encoders write little-endian (header 00 01 00 00).
#include <cstdint>
#include <span>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::msgs {

Result<PointCloud2Msg> decode_pointcloud2_cdr(std::span<const uint8_t> data);
Result<ImuMsg> decode_imu_cdr(std::span<const uint8_t> data);
std::vector<uint8_t> encode_pointcloud2_cdr(const PointCloud2Msg& msg);
std::vector<uint8_t> encode_imu_cdr(const ImuMsg& msg);

}  // namespace slict::msgs
