// ROS 1 serialisation of sensor_msgs/PointCloud2 and sensor_msgs/Imu: little-endian, no alignment,
// strings and variable arrays prefixed by a uint32 length, time as (uint32 sec, uint32 nsec).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "ros1_msgs.hpp"
#include "rosbag1_bytes.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::io::detail {

using msgs::HeaderMsg;
using msgs::ImuMsg;
using msgs::PointCloud2Msg;
using msgs::PointFieldMsg;

namespace {

using ros1_detail::ByteCursor;
using ros1_detail::ByteSink;

/// Reads the fields of one message; errors name the message type, the field and the byte offset.
class FieldReader {
 public:
  FieldReader(std::span<const uint8_t> data, const char* type) : cursor_(data), type_(type) {}

  template <class T>
  Status scalar(T& v, const char* field) {
    if (!cursor_.read(v)) return short_data(field, sizeof(T));
    return ok_status();
  }
  Status boolean(bool& v, const char* field) {
    uint8_t byte = 0;
    SLICT_RETURN_IF_ERROR(scalar(byte, field));
    v = byte != 0;
    return ok_status();
  }
  Status doubles(double* v, size_t n, const char* field) {
    for (size_t i = 0; i < n; ++i) SLICT_RETURN_IF_ERROR(scalar(v[i], field));
    return ok_status();
  }
  /// A uint32 length, then that many bytes.
  Status bytes(std::span<const uint8_t>& out, const char* field) {
    uint32_t length = 0;
    SLICT_RETURN_IF_ERROR(scalar(length, field));
    if (!cursor_.read_bytes(length, out)) return short_data(field, length);
    return ok_status();
  }
  Status string(std::string& out, const char* field) {
    std::span<const uint8_t> raw;
    SLICT_RETURN_IF_ERROR(bytes(raw, field));
    out.assign(raw.begin(), raw.end());
    return ok_status();
  }
  /// A uint32 element count whose elements take at least `min_element_bytes` each.
  Status count(uint32_t& n, size_t min_element_bytes, const char* field) {
    SLICT_RETURN_IF_ERROR(scalar(n, field));
    if (static_cast<uint64_t>(n) * min_element_bytes > cursor_.remaining()) {
      return make_error(ErrorCode::kCorrupt, std::string(type_) + ": " + field + " count " + std::to_string(n) +
                                                 " at offset " + std::to_string(cursor_.pos() - 4) +
                                                 " does not fit in the " + std::to_string(cursor_.remaining()) +
                                                 " bytes left");
    }
    return ok_status();
  }
  Status header(HeaderMsg& h) {
    uint32_t sec = 0;
    uint32_t nsec = 0;
    SLICT_RETURN_IF_ERROR(scalar(h.seq, "header.seq"));
    SLICT_RETURN_IF_ERROR(scalar(sec, "header.stamp.sec"));
    SLICT_RETURN_IF_ERROR(scalar(nsec, "header.stamp.nsec"));
    h.stamp = Time::from_sec_nsec(sec, nsec);
    return string(h.frame_id, "header.frame_id");
  }
  Status finish() const {
    if (cursor_.at_end()) return ok_status();
    return make_error(ErrorCode::kCorrupt, std::string(type_) + ": " + std::to_string(cursor_.remaining()) +
                                               " bytes after the last field, at offset " +
                                               std::to_string(cursor_.pos()));
  }

 private:
  Error short_data(const char* field, size_t need) const {
    return make_error(ErrorCode::kTruncated, std::string(type_) + ": " + field + " needs " + std::to_string(need) +
                                                 " bytes at offset " + std::to_string(cursor_.pos()) + ", " +
                                                 std::to_string(cursor_.remaining()) + " left");
  }

  ByteCursor cursor_;
  const char* type_;
};

void put_header(ByteSink& out, const HeaderMsg& h) {
  out.put(h.seq);
  out.put(static_cast<uint32_t>(h.stamp.sec_part()));
  out.put(static_cast<uint32_t>(h.stamp.nsec_part()));
  out.put(static_cast<uint32_t>(h.frame_id.size()));
  out.put_bytes(h.frame_id);
}

void put_string(ByteSink& out, const std::string& s) {
  out.put(static_cast<uint32_t>(s.size()));
  out.put_bytes(s);
}

void put_doubles(ByteSink& out, const double* v, size_t n) {
  for (size_t i = 0; i < n; ++i) out.put(v[i]);
}

Status read_point_field(FieldReader& in, PointFieldMsg& f) {
  SLICT_RETURN_IF_ERROR(in.string(f.name, "fields[].name"));
  SLICT_RETURN_IF_ERROR(in.scalar(f.offset, "fields[].offset"));
  SLICT_RETURN_IF_ERROR(in.scalar(f.datatype, "fields[].datatype"));
  return in.scalar(f.count, "fields[].count");
}

}  // namespace

Result<PointCloud2Msg> decode_pointcloud2_ros1(std::span<const uint8_t> data) {
  FieldReader in(data, msgs::kPointCloud2Ros1);
  PointCloud2Msg msg;
  SLICT_RETURN_IF_ERROR(in.header(msg.header));
  SLICT_RETURN_IF_ERROR(in.scalar(msg.height, "height"));
  SLICT_RETURN_IF_ERROR(in.scalar(msg.width, "width"));
  uint32_t field_count = 0;
  constexpr size_t kMinFieldBytes = 4 + 4 + 1 + 4;  // empty name, offset, datatype, count
  SLICT_RETURN_IF_ERROR(in.count(field_count, kMinFieldBytes, "fields"));
  msg.fields.resize(field_count);
  for (PointFieldMsg& f : msg.fields) SLICT_RETURN_IF_ERROR(read_point_field(in, f));
  SLICT_RETURN_IF_ERROR(in.boolean(msg.is_bigendian, "is_bigendian"));
  SLICT_RETURN_IF_ERROR(in.scalar(msg.point_step, "point_step"));
  SLICT_RETURN_IF_ERROR(in.scalar(msg.row_step, "row_step"));
  std::span<const uint8_t> points;
  SLICT_RETURN_IF_ERROR(in.bytes(points, "data"));
  msg.data.assign(points.begin(), points.end());
  SLICT_RETURN_IF_ERROR(in.boolean(msg.is_dense, "is_dense"));
  SLICT_RETURN_IF_ERROR(in.finish());
  return msg;
}

Result<ImuMsg> decode_imu_ros1(std::span<const uint8_t> data) {
  FieldReader in(data, msgs::kImuRos1);
  ImuMsg msg;
  SLICT_RETURN_IF_ERROR(in.header(msg.header));
  SLICT_RETURN_IF_ERROR(in.doubles(msg.orientation, 4, "orientation"));
  SLICT_RETURN_IF_ERROR(in.doubles(msg.orientation_covariance, 9, "orientation_covariance"));
  SLICT_RETURN_IF_ERROR(in.doubles(msg.angular_velocity, 3, "angular_velocity"));
  SLICT_RETURN_IF_ERROR(in.doubles(msg.angular_velocity_covariance, 9, "angular_velocity_covariance"));
  SLICT_RETURN_IF_ERROR(in.doubles(msg.linear_acceleration, 3, "linear_acceleration"));
  SLICT_RETURN_IF_ERROR(in.doubles(msg.linear_acceleration_covariance, 9, "linear_acceleration_covariance"));
  SLICT_RETURN_IF_ERROR(in.finish());
  return msg;
}

std::vector<uint8_t> encode_pointcloud2_ros1(const PointCloud2Msg& msg) {
  std::vector<uint8_t> bytes;
  size_t size = 16 + msg.header.frame_id.size() + 8 + 4 + 1 + 4 + 4 + 4 + msg.data.size() + 1;
  for (const PointFieldMsg& f : msg.fields) size += 13 + f.name.size();
  bytes.reserve(size);
  ByteSink out(bytes);
  put_header(out, msg.header);
  out.put(msg.height);
  out.put(msg.width);
  out.put(static_cast<uint32_t>(msg.fields.size()));
  for (const PointFieldMsg& f : msg.fields) {
    put_string(out, f.name);
    out.put(f.offset);
    out.put(f.datatype);
    out.put(f.count);
  }
  out.put(static_cast<uint8_t>(msg.is_bigendian ? 1 : 0));
  out.put(msg.point_step);
  out.put(msg.row_step);
  out.put(static_cast<uint32_t>(msg.data.size()));
  out.put_bytes(msg.data);
  out.put(static_cast<uint8_t>(msg.is_dense ? 1 : 0));
  return bytes;
}

std::vector<uint8_t> encode_imu_ros1(const ImuMsg& msg) {
  std::vector<uint8_t> bytes;
  bytes.reserve(16 + msg.header.frame_id.size() + 37 * sizeof(double));
  ByteSink out(bytes);
  put_header(out, msg.header);
  put_doubles(out, msg.orientation, 4);
  put_doubles(out, msg.orientation_covariance, 9);
  put_doubles(out, msg.angular_velocity, 3);
  put_doubles(out, msg.angular_velocity_covariance, 9);
  put_doubles(out, msg.linear_acceleration, 3);
  put_doubles(out, msg.linear_acceleration_covariance, 9);
  return bytes;
}

}  // namespace slict::io::detail
