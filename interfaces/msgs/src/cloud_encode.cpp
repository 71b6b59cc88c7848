// PointCloud -> PointCloud2 in the layouts real drivers publish (CloudLayout), and ImuSample -> Imu:
// the inverse of cloud_decode.cpp, for bag writers and the simulator.
#include <cmath>
#include <limits>

#include "slict/msgs/cloud_decode.hpp"
#include "slict/msgs/cloud_fields.hpp"

namespace slict::msgs {
namespace {

using detail::write_value;

uint32_t align_up(uint32_t offset, uint32_t alignment) { return (offset + alignment - 1) / alignment * alignment; }

struct TimeFieldSpec {
  const char* name = nullptr;
  uint8_t type = 0;
};

TimeFieldSpec time_field_spec(CloudTimeConvention convention) {
  switch (convention) {
    case CloudTimeConvention::kOusterT: return {"t", PointFieldMsg::kUint32};
    case CloudTimeConvention::kVelodyneTime: return {"time", PointFieldMsg::kFloat32};
    case CloudTimeConvention::kLivoxOffsetTime: return {"offset_time", PointFieldMsg::kUint32};
    case CloudTimeConvention::kHesaiTimestamp: return {"timestamp", PointFieldMsg::kFloat64};
    case CloudTimeConvention::kNone: break;
  }
  return {};
}

/// Appends a field at the next offset aligned to its size.
void add_field(PointCloud2Msg& msg, const char* name, uint8_t type, uint32_t& offset) {
  const uint32_t size = datatype_size(type);
  offset = align_up(offset, size);
  msg.fields.push_back(PointFieldMsg{name, offset, type, 1});
  offset += size;
}

Status build_fields(PointCloud2Msg& msg, const CloudLayout& layout) {
  if (layout.intensity_datatype != 0 && datatype_size(layout.intensity_datatype) == 0) {
    return make_error(ErrorCode::kInvalidArgument,
                      "CloudLayout: unknown intensity datatype " + std::to_string(layout.intensity_datatype));
  }
  if (layout.height == 0) return make_error(ErrorCode::kInvalidArgument, "CloudLayout: height must be at least 1");
  if (layout.padding > 4096) return make_error(ErrorCode::kInvalidArgument, "CloudLayout: padding above 4096 bytes");
  const uint8_t xyz = layout.xyz_float64 ? PointFieldMsg::kFloat64 : PointFieldMsg::kFloat32;
  uint32_t offset = 0;
  add_field(msg, "x", xyz, offset);
  add_field(msg, "y", xyz, offset);
  add_field(msg, "z", xyz, offset);
  if (layout.intensity_datatype != 0) add_field(msg, "intensity", layout.intensity_datatype, offset);
  if (layout.ring) add_field(msg, "ring", PointFieldMsg::kUint16, offset);
  const TimeFieldSpec time = time_field_spec(layout.time);
  if (time.name != nullptr) add_field(msg, time.name, time.type, offset);
  msg.point_step = align_up(offset, 4) + layout.padding;
  return ok_status();
}

/// The value the time field holds for a point at `point_time` (header stamp `header`).
Result<double> time_value(CloudTimeConvention convention, Time point_time, Time header, size_t index) {
  const int64_t rel_ns = (point_time - header).ns();
  switch (convention) {
    case CloudTimeConvention::kOusterT:
    case CloudTimeConvention::kLivoxOffsetTime:
      if (rel_ns < 0 || rel_ns > int64_t{std::numeric_limits<uint32_t>::max()}) {
        return make_error(ErrorCode::kInvalidArgument,
                          "point " + std::to_string(index) + ": offset " + std::to_string(rel_ns) +
                              " ns from the header stamp does not fit an uint32 ns time field");
      }
      return static_cast<double>(rel_ns);
    case CloudTimeConvention::kVelodyneTime: return static_cast<double>(rel_ns) * 1e-9;
    case CloudTimeConvention::kHesaiTimestamp:
      return static_cast<double>(point_time.sec_part()) + static_cast<double>(point_time.nsec_part()) * 1e-9;
    case CloudTimeConvention::kNone: break;
  }
  return 0.0;
}

void write_point(uint8_t* p, const PointCloud2Msg& msg, const Point& pt, double time, bool swap) {
  const double coords[3] = {static_cast<double>(pt.x), static_cast<double>(pt.y), static_cast<double>(pt.z)};
  for (size_t i = 0; i < msg.fields.size(); ++i) {
    const PointFieldMsg& f = msg.fields[i];
    double v = time;
    if (i < 3) {
      v = coords[i];
    } else if (f.name == "intensity") {
      v = static_cast<double>(pt.intensity);
    } else if (f.name == "ring") {
      v = static_cast<double>(pt.ring);
    }
    write_value(p + f.offset, f.datatype, v, swap);
  }
}

}  // namespace

Result<PointCloud2Msg> make_pointcloud2(const PointCloud& cloud, const CloudLayout& layout) {
  PointCloud2Msg msg;
  SLICT_RETURN_IF_ERROR(build_fields(msg, layout));
  constexpr int64_t kMaxStampNs = 4000000000000000000;  // year 2096: keeps stamp + offset from overflowing
  if (cloud.stamp.ns() > kMaxStampNs || cloud.stamp.ns() < -kMaxStampNs) {
    return make_error(ErrorCode::kInvalidArgument, "make_pointcloud2: stamp " + cloud.stamp.to_string() +
                                                       " is beyond the year 2096");
  }
  if (layout.sweep_period < Duration() || layout.sweep_period > Duration::seconds(10.0)) {
    return make_error(ErrorCode::kInvalidArgument, "CloudLayout: sweep_period must be in [0, 10] s");
  }
  const Duration header_shift = layout.stamp_position == StampPosition::kEnd ? layout.sweep_period : Duration();
  msg.header.stamp = cloud.stamp + header_shift;
  msg.header.frame_id = cloud.frame_id;
  msg.is_bigendian = layout.big_endian;
  msg.height = layout.height;
  const size_t n = cloud.points.size();
  const uint64_t width = (uint64_t{n} + layout.height - 1) / layout.height;
  if (width * msg.point_step > std::numeric_limits<uint32_t>::max()) {
    return make_error(ErrorCode::kInvalidArgument, "make_pointcloud2: " + std::to_string(n) +
                                                       " points do not fit one PointCloud2 row (row_step is uint32)");
  }
  msg.width = static_cast<uint32_t>(width);
  msg.row_step = msg.width * msg.point_step;
  msg.data.assign(size_t{msg.row_step} * msg.height, 0);
  const bool swap = detail::needs_swap(layout.big_endian);
  bool dense = true;
  const Time time_origin = layout.relative_to_sweep_start ? cloud.stamp : msg.header.stamp;
  for (size_t i = 0; i < n; ++i) {
    const Point& pt = cloud.points[i];
    SLICT_ASSIGN_OR_RETURN(const double t, time_value(layout.time, cloud.point_time(i), time_origin, i));
    write_point(msg.data.data() + i * msg.point_step, msg, pt, t, swap);
    dense = dense && std::isfinite(pt.x) && std::isfinite(pt.y) && std::isfinite(pt.z);
  }
  Point padding;
  padding.x = padding.y = padding.z = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = n; i < size_t{msg.width} * msg.height; ++i) {
    write_point(msg.data.data() + i * msg.point_step, msg, padding, 0.0, swap);
    dense = false;
  }
  msg.is_dense = dense;
  return msg;
}

ImuMsg make_imu_msg(const ImuSample& sample, const std::string& frame_id) {
  ImuMsg msg;
  msg.header.stamp = sample.stamp;
  msg.header.frame_id = frame_id;
  msg.orientation_covariance[0] = -1.0;
  for (int i = 0; i < 3; ++i) {
    msg.angular_velocity[i] = sample.gyro[i];
    msg.linear_acceleration[i] = sample.accel[i];
  }
  return msg;
}

}  // namespace slict::msgs
