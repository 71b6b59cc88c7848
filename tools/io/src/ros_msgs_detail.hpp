#pragma once
// Private to slict_io: the per-encoding halves of ros_msgs.hpp. ros_msgs_common.cpp dispatches on
// Encoding to these; ros_msgs_ros1.cpp implements the ROS 1 serialisation, ros_msgs_cdr.cpp plain CDR
// (XCDR1, little-endian, with the 4-byte encapsulation header).
#include <cstdint>
#include <span>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/io/ros_msgs.hpp"

namespace slict::io::detail {

Result<PointCloud2Msg> decode_pointcloud2_ros1(std::span<const uint8_t> data);
Result<ImuMsg> decode_imu_ros1(std::span<const uint8_t> data);
std::vector<uint8_t> encode_pointcloud2_ros1(const PointCloud2Msg& msg);
std::vector<uint8_t> encode_imu_ros1(const ImuMsg& msg);

Result<PointCloud2Msg> decode_pointcloud2_cdr(std::span<const uint8_t> data);
Result<ImuMsg> decode_imu_cdr(std::span<const uint8_t> data);
std::vector<uint8_t> encode_pointcloud2_cdr(const PointCloud2Msg& msg);
std::vector<uint8_t> encode_imu_cdr(const ImuMsg& msg);

}  // namespace slict::io::detail
