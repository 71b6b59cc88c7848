// sensor_msgs/msg/PointCloud2 and sensor_msgs/msg/Imu in plain CDR (XCDR1), field by field in the order
// of their ROS 2 .msg definitions (tools/io's msg_encoding.cpp holds the texts bags store).
#include <cstdint>
#include <limits>
#include <string>

#include "cdr_stream.hpp"
#include "slict/msgs/cdr.hpp"

namespace slict::msgs {
namespace {

// builtin_interfaces/Time: int32 sec, uint32 nanosec.
Status read_header(cdr::Reader& in, HeaderMsg& header) {
  int32_t sec = 0;
  uint32_t nanosec = 0;
  SLICT_RETURN_IF_ERROR(in.read(sec));
  SLICT_RETURN_IF_ERROR(in.read(nanosec));
  header.seq = 0;
  header.stamp = Time::from_sec_nsec(sec, nanosec);
  return in.read_string(header.frame_id);
}

void write_header(cdr::Writer& out, const HeaderMsg& header) {
  const int64_t sec = header.stamp.sec_part();
  const bool fits = sec >= std::numeric_limits<int32_t>::min() && sec <= std::numeric_limits<int32_t>::max();
  // A stamp outside int32 seconds cannot be written; it saturates rather than wrapping around.
  out.write(fits ? static_cast<int32_t>(sec)
                 : (sec < 0 ? std::numeric_limits<int32_t>::min() : std::numeric_limits<int32_t>::max()));
  out.write(static_cast<uint32_t>(header.stamp.nsec_part()));
  out.write_string(header.frame_id);
}

Status read_point_field(cdr::Reader& in, PointFieldMsg& field) {
  SLICT_RETURN_IF_ERROR(in.read_string(field.name));
  SLICT_RETURN_IF_ERROR(in.read(field.offset));
  SLICT_RETURN_IF_ERROR(in.read(field.datatype));
  return in.read(field.count);
}

Status read_pointcloud2(cdr::Reader& in, PointCloud2Msg& msg) {
  SLICT_RETURN_IF_ERROR(read_header(in, msg.header));
  SLICT_RETURN_IF_ERROR(in.read(msg.height));
  SLICT_RETURN_IF_ERROR(in.read(msg.width));
  uint32_t field_count = 0;
  constexpr size_t kMinPointFieldBytes = 13;  // empty name length, offset, datatype, count
  SLICT_RETURN_IF_ERROR(in.read_count(field_count, kMinPointFieldBytes));
  msg.fields.resize(field_count);
  for (PointFieldMsg& field : msg.fields) SLICT_RETURN_IF_ERROR(read_point_field(in, field));
  SLICT_RETURN_IF_ERROR(in.read(msg.is_bigendian));
  SLICT_RETURN_IF_ERROR(in.read(msg.point_step));
  SLICT_RETURN_IF_ERROR(in.read(msg.row_step));
  SLICT_RETURN_IF_ERROR(in.read_bytes(msg.data));
  return in.read(msg.is_dense);
}

Status read_imu(cdr::Reader& in, ImuMsg& msg) {
  SLICT_RETURN_IF_ERROR(read_header(in, msg.header));
  SLICT_RETURN_IF_ERROR(in.read_array(msg.orientation));
  SLICT_RETURN_IF_ERROR(in.read_array(msg.orientation_covariance));
  SLICT_RETURN_IF_ERROR(in.read_array(msg.angular_velocity));
  SLICT_RETURN_IF_ERROR(in.read_array(msg.angular_velocity_covariance));
  SLICT_RETURN_IF_ERROR(in.read_array(msg.linear_acceleration));
  return in.read_array(msg.linear_acceleration_covariance);
}

}  // namespace

Result<PointCloud2Msg> decode_pointcloud2_cdr(std::span<const uint8_t> data) {
  SLICT_ASSIGN_OR_RETURN(cdr::Reader in, cdr::Reader::open(data, "sensor_msgs/msg/PointCloud2"));
  PointCloud2Msg msg;
  SLICT_RETURN_IF_ERROR(read_pointcloud2(in, msg));
  return msg;
}

Result<ImuMsg> decode_imu_cdr(std::span<const uint8_t> data) {
  SLICT_ASSIGN_OR_RETURN(cdr::Reader in, cdr::Reader::open(data, "sensor_msgs/msg/Imu"));
  ImuMsg msg;
  SLICT_RETURN_IF_ERROR(read_imu(in, msg));
  return msg;
}

std::vector<uint8_t> encode_pointcloud2_cdr(const PointCloud2Msg& msg) {
  cdr::Writer out(64 + msg.header.frame_id.size() + 32 * msg.fields.size() + msg.data.size());
  write_header(out, msg.header);
  out.write(msg.height);
  out.write(msg.width);
  out.write(static_cast<uint32_t>(msg.fields.size()));
  for (const PointFieldMsg& field : msg.fields) {
    out.write_string(field.name);
    out.write(field.offset);
    out.write(field.datatype);
    out.write(field.count);
  }
  out.write(msg.is_bigendian);
  out.write(msg.point_step);
  out.write(msg.row_step);
  out.write_bytes(msg.data);
  out.write(msg.is_dense);
  return std::move(out).finish();
}

std::vector<uint8_t> encode_imu_cdr(const ImuMsg& msg) {
  cdr::Writer out(64 + msg.header.frame_id.size() + 8 * 37);
  write_header(out, msg.header);
  out.write_array(msg.orientation);
  out.write_array(msg.orientation_covariance);
  out.write_array(msg.angular_velocity);
  out.write_array(msg.angular_velocity_covariance);
  out.write_array(msg.linear_acceleration);
  out.write_array(msg.linear_acceleration_covariance);
  return std::move(out).finish();
}

}  // namespace slict::msgs
