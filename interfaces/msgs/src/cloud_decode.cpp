// PointCloud2 -> PointCloud with explicit conventions (cloud_decode.hpp documents every rule).
#include "slict/msgs/cloud_decode.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "slict/msgs/cloud_fields.hpp"

namespace slict::msgs {
namespace {

using detail::FieldAccess;

constexpr int64_t kNsPerSecond = 1000000000;
constexpr double kAbsoluteThresholdSeconds = 1e6;  // sensors.hpp: PointTimeReference::kAuto

Error layout_error(const PointCloud2Msg& msg, const std::string& what) {
  return make_error(ErrorCode::kUnsupported, "PointCloud2 " + what + " (fields: " + describe_fields(msg) + ")");
}

/// A field this decoder reads: present, known type, inside point_step.
Result<std::optional<FieldAccess>> access_field(const PointCloud2Msg& msg, const std::string& name) {
  const PointFieldMsg* f = detail::find_field(msg.fields, name);
  if (f == nullptr) return std::optional<FieldAccess>();
  const uint32_t size = datatype_size(f->datatype);
  if (size == 0) return layout_error(msg, "field '" + name + "' has an unknown datatype " + std::to_string(f->datatype));
  if (f->count == 0) return layout_error(msg, "field '" + name + "' has count 0");
  if (uint64_t{f->offset} + size > msg.point_step) {
    return layout_error(msg, "field '" + name + "' (" + std::to_string(size) + " bytes at offset " +
                                 std::to_string(f->offset) + ") reaches past point_step " + std::to_string(msg.point_step));
  }
  return std::optional<FieldAccess>(FieldAccess{name, f->offset, f->datatype, detail::needs_swap(msg.is_bigendian)});
}

/// The first present of `names`.
Result<std::optional<FieldAccess>> access_first(const PointCloud2Msg& msg, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    SLICT_ASSIGN_OR_RETURN(std::optional<FieldAccess> f, access_field(msg, name));
    if (f) return f;
  }
  return std::optional<FieldAccess>();
}

Result<FieldAccess> access_coordinate(const PointCloud2Msg& msg, const char* name) {
  SLICT_ASSIGN_OR_RETURN(std::optional<FieldAccess> f, access_field(msg, name));
  if (!f) return layout_error(msg, std::string("has no field '") + name + "'");
  if (!detail::is_float_type(f->type)) {
    return layout_error(msg, std::string("field '") + name + "' is " + datatype_name(f->type) +
                                 "; coordinates must be float32 or float64");
  }
  return *f;
}

Status check_sizes(const PointCloud2Msg& msg, std::span<const uint8_t> bytes) {
  if (msg.point_step == 0) return layout_error(msg, "has point_step 0");
  const uint64_t row_bytes = uint64_t{msg.width} * msg.point_step;
  if (msg.row_step < row_bytes) {
    return layout_error(msg, "row_step " + std::to_string(msg.row_step) + " is below width " +
                                 std::to_string(msg.width) + " x point_step " + std::to_string(msg.point_step));
  }
  const uint64_t expected = uint64_t{msg.row_step} * msg.height;
  if (bytes.size() != expected) {
    return layout_error(msg, "data has " + std::to_string(bytes.size()) + " bytes, but height " +
                                 std::to_string(msg.height) + " x row_step " + std::to_string(msg.row_step) + " = " +
                                 std::to_string(expected));
  }
  return ok_status();
}

/// How per-point times are read and converted.
struct TimePlan {
  PointTimeSource source = PointTimeSource::kInstantaneous;
  FieldAccess field;
  int64_t unit_ns = 1;       // nanoseconds per unit of the field
  bool absolute = false;
  bool from_sweep_start = false;  // relative values count from the sweep start, not the header stamp

  const char* reference_name() const { return absolute ? "absolute" : from_sweep_start ? "from sweep start" : "relative"; }
};

int64_t unit_to_ns(PointTimeUnit unit) {
  switch (unit) {
    case PointTimeUnit::kNanoseconds: return 1;
    case PointTimeUnit::kMicroseconds: return 1000;
    case PointTimeUnit::kMilliseconds: return 1000000;
    case PointTimeUnit::kSeconds: return kNsPerSecond;
    case PointTimeUnit::kAuto: break;
  }
  return 0;
}

const char* unit_name(int64_t unit_ns) {
  switch (unit_ns) {
    case 1: return "ns";
    case 1000: return "us";
    case 1000000: return "ms";
    default: return "s";
  }
}

Result<int64_t> resolve_unit(const PointCloud2Msg& msg, const FieldAccess& f, PointTimeUnit unit) {
  if (unit != PointTimeUnit::kAuto) {
    const int64_t ns = unit_to_ns(unit);
    if (ns == 0) return make_error(ErrorCode::kInvalidArgument, "time_unit: unknown value");
    return ns;
  }
  if (f.name == "t" || f.name == "offset_time") return int64_t{1};
  if (f.name == "time" || f.name == "timestamp") return kNsPerSecond;
  return layout_error(msg, "time field '" + f.name + "' (" + datatype_name(f.type) +
                               ") has no known unit convention; set time_unit");
}

/// The rows a decoder visits: none when the cloud has width 0, whatever its height says (with row_step and the
/// data 0 any height is a consistent empty layout, and 4 G empty rows take seconds: the fuzzers' timeouts).
uint32_t rows_with_points(const PointCloud2Msg& msg) { return msg.width == 0 ? 0 : msg.height; }

/// The largest |value| of the time field, in seconds.
double max_abs_seconds(const PointCloud2Msg& msg, std::span<const uint8_t> bytes, const FieldAccess& f, int64_t unit_ns) {
  double max_abs = 0;
  const uint32_t height = rows_with_points(msg);
  for (uint32_t r = 0; r < height; ++r) {
    const uint8_t* row = bytes.data() + uint64_t{r} * msg.row_step;
    for (uint32_t c = 0; c < msg.width; ++c) {
      const double v = std::fabs(f.read_double(row + uint64_t{c} * msg.point_step));
      if (std::isfinite(v)) max_abs = std::max(max_abs, v);
    }
  }
  return max_abs * static_cast<double>(unit_ns) * 1e-9;
}

Result<TimePlan> plan_times(const PointCloud2Msg& msg, std::span<const uint8_t> bytes, const LidarOptions& options) {
  TimePlan plan;
  std::optional<FieldAccess> field;
  if (options.time_field == "auto") {
    SLICT_ASSIGN_OR_RETURN(field, access_first(msg, {"t", "offset_time", "time", "timestamp"}));
  } else if (options.time_field != "none") {
    SLICT_ASSIGN_OR_RETURN(field, access_field(msg, options.time_field));
  }
  if (!field) {
    switch (options.missing_time) {
      case MissingPointTime::kError:
        return layout_error(msg, "has no per-point time field (time_field '" + options.time_field +
                                     "'); set missing_time to azimuth or instantaneous, or name the field");
      case MissingPointTime::kAzimuth: plan.source = PointTimeSource::kAzimuth; return plan;
      case MissingPointTime::kInstantaneous: plan.source = PointTimeSource::kInstantaneous; return plan;
    }
    return make_error(ErrorCode::kInvalidArgument, "missing_time: unknown value");
  }
  plan.source = PointTimeSource::kField;
  plan.field = *field;
  SLICT_ASSIGN_OR_RETURN(plan.unit_ns, resolve_unit(msg, plan.field, options.time_unit));
  switch (options.time_reference) {
    case PointTimeReference::kRelative: plan.absolute = false; break;
    case PointTimeReference::kAbsolute: plan.absolute = true; break;
    case PointTimeReference::kSweepStart: plan.from_sweep_start = true; break;
    case PointTimeReference::kAuto:
      plan.absolute = max_abs_seconds(msg, bytes, plan.field, plan.unit_ns) > kAbsoluteThresholdSeconds;
      break;
  }
  if (plan.absolute && plan.field.type == PointFieldMsg::kFloat32) {
    return layout_error(msg, "time field '" + plan.field.name +
                                 "' holds absolute times in float32, whose resolution at Unix times is over a minute");
  }
  return plan;
}

std::string convention_text(const TimePlan& plan, const LidarOptions& options) {
  char buf[96];
  switch (plan.source) {
    case PointTimeSource::kField:
      return datatype_name(plan.field.type) + std::string(" ") + unit_name(plan.unit_ns) +
             " " + plan.reference_name();
    case PointTimeSource::kAzimuth:
      std::snprintf(buf, sizeof(buf), "azimuth %s %.4g s",
                    options.spin_direction == SpinDirection::kClockwise ? "cw" : "ccw", options.sweep_period.seconds());
      return buf;
    case PointTimeSource::kInstantaneous: return "instantaneous";
  }
  return "";
}

/// Converts one point's time value to ns after the sweep start `start` (lidar clock); nullopt when it
/// does not fit in int64 on the way.
struct TimeConverter {
  TimePlan plan;
  Time header;          // lidar clock
  Time start;           // sweep start, lidar clock
  int64_t limit;        // the largest |integer value| whose ns fit int64: INT64_MAX / plan.unit_ns

  std::optional<int64_t> dt_ns(const uint8_t* point) const {
    if (detail::is_integer_type(plan.field.type)) return from_integer(plan.field.read_int64(point));
    const double v = plan.field.read_double(point);
    if (!std::isfinite(v)) return std::nullopt;
    if (plan.absolute) {
      // Subtract whole seconds first so the double keeps the sub-microsecond part (Sterbenz).
      const double seconds = v * (static_cast<double>(plan.unit_ns) * 1e-9);
      const double rel = (seconds - static_cast<double>(start.sec_part())) * 1e9 - static_cast<double>(start.nsec_part());
      if (!(std::fabs(rel) < 9e18)) return std::nullopt;
      return std::llround(rel);
    }
    const double ns = v * static_cast<double>(plan.unit_ns);
    if (!(std::fabs(ns) < 9e18)) return std::nullopt;
    return std::llround(ns) + (plan.from_sweep_start ? 0 : header.ns() - start.ns());
  }

  /// dt_ns() of an integer field's value `v`.
  std::optional<int64_t> from_integer(int64_t v) const {
    if (v > limit || v < -limit) return std::nullopt;
    const int64_t ns = v * plan.unit_ns;
    const int64_t base = plan.absolute ? 0 : plan.from_sweep_start ? start.ns() : header.ns();
    int64_t offset = 0, dt = 0;
    if (__builtin_sub_overflow(base, start.ns(), &offset) || __builtin_add_overflow(offset, ns, &dt)) {
      return std::nullopt;
    }
    return dt;
  }
};

uint16_t ring_value(double v, bool& bad) {
  if (v == 65535.0) return Point::kNoRing;
  if (!(v >= 0 && v <= 65534.0) || v != std::floor(v)) {
    bad = true;
    return Point::kNoRing;
  }
  return static_cast<uint16_t>(v);
}

struct Fields {
  FieldAccess x, y, z;
  std::optional<FieldAccess> intensity, ring;
};

Result<Fields> access_fields(const PointCloud2Msg& msg) {
  Fields f;
  SLICT_ASSIGN_OR_RETURN(f.x, access_coordinate(msg, "x"));
  SLICT_ASSIGN_OR_RETURN(f.y, access_coordinate(msg, "y"));
  SLICT_ASSIGN_OR_RETURN(f.z, access_coordinate(msg, "z"));
  SLICT_ASSIGN_OR_RETURN(f.intensity, access_first(msg, {"intensity", "reflectivity", "signal"}));
  SLICT_ASSIGN_OR_RETURN(f.ring, access_first(msg, {"ring", "channel", "line"}));
  return f;
}

/// The common layout read with direct loads (read_points<true>): native byte order, float32 coordinates and
/// intensity, uint16 ring, int32 time. The values are the same as through FieldAccess: a float32 read as
/// double and back is itself, and every uint16 is a valid ring (65535 is Point::kNoRing).
bool typed_layout(const Fields& f, const TimePlan& plan) {
  const auto is = [](const FieldAccess& a, uint8_t type) { return a.type == type && !a.swap; };
  return is(f.x, PointFieldMsg::kFloat32) && is(f.y, PointFieldMsg::kFloat32) && is(f.z, PointFieldMsg::kFloat32) &&
         (!f.intensity || is(*f.intensity, PointFieldMsg::kFloat32)) && (!f.ring || is(*f.ring, PointFieldMsg::kUint16)) &&
         (plan.source != PointTimeSource::kField || is(plan.field, PointFieldMsg::kInt32));
}

Status check_options(const LidarOptions& options) {
  const int64_t period = options.sweep_period.ns();
  if (period < 0 || period > std::numeric_limits<int32_t>::max()) {
    return make_error(ErrorCode::kInvalidArgument, "sweep_period: must be in [0, 2.1] s");
  }
  if (!(options.min_range >= 0) || !(options.max_range >= options.min_range)) {
    return make_error(ErrorCode::kInvalidArgument, "min_range/max_range: need 0 <= min_range <= max_range");
  }
  return ok_status();
}

/// Stamps this far from 1970 (year 2096) are corrupt; the bound keeps stamp arithmetic from overflowing.
constexpr int64_t kMaxStampNs = 4000000000000000000;

Status check_stamp(Time stamp) {
  if (stamp.ns() > kMaxStampNs || stamp.ns() < -kMaxStampNs) {
    return make_error(ErrorCode::kCorrupt, "header stamp " + stamp.to_string() + " is beyond the year 2096");
  }
  return ok_status();
}

Error time_error(const TimePlan& plan, uint64_t index, const std::string& what) {
  return make_error(ErrorCode::kCorrupt, "point " + std::to_string(index) + ": time field '" + plan.field.name +
                                             "' (" + datatype_name(plan.field.type) + ", read as " +
                                             unit_name(plan.unit_ns) + " " + plan.reference_name() +
                                             ") " + what + "; check time_unit, time_reference and the stamp");
}

/// Reads every point, filters, and fills cloud points with dt from the time field (when there is one).
/// kTyped: the layout is typed_layout().
template <bool kTyped>
Status read_points(const PointCloud2Msg& msg, std::span<const uint8_t> bytes, const Fields& f, const TimePlan& plan, const TimeConverter& conv,
                   const LidarOptions& options, uint8_t lidar_id, DecodedCloud& out) {
  std::vector<Point>& points = out.cloud.points;
  points.reserve(out.stats.input_points);
  // Loop invariants and counters in locals: the stores into `points` cannot alias them.
  const double min2 = options.min_range * options.min_range;
  const double max2 = options.max_range * options.max_range;
  const uint32_t ox = f.x.offset, oy = f.y.offset, oz = f.z.offset;
  const uint32_t oi = f.intensity ? f.intensity->offset : 0, oring = f.ring ? f.ring->offset : 0;
  const bool has_intensity = f.intensity.has_value(), has_ring = f.ring.has_value();
  const bool timed = plan.source == PointTimeSource::kField;
  const uint32_t ot = plan.field.offset;
  const TimeConverter tc = conv;
  const uint32_t height = rows_with_points(msg), width = msg.width, step = msg.point_step, row_step = msg.row_step;
  const uint8_t* data = bytes.data();
  uint64_t dropped_nan = 0, dropped_zero = 0, dropped_range = 0, bad_ring = 0;
  uint64_t index = 0;
  for (uint32_t r = 0; r < height; ++r) {
    const uint8_t* row = data + uint64_t{r} * row_step;
    for (uint32_t c = 0; c < width; ++c, ++index) {
      const uint8_t* p = row + uint64_t{c} * step;
      // Classified as the float32 coordinates the point keeps (float64 values may round to 0 or inf).
      float x = 0, y = 0, z = 0;
      if constexpr (kTyped) {
        x = detail::load<float>(p + ox, false);
        y = detail::load<float>(p + oy, false);
        z = detail::load<float>(p + oz, false);
      } else {
        x = static_cast<float>(f.x.read_double(p));
        y = static_cast<float>(f.y.read_double(p));
        z = static_cast<float>(f.z.read_double(p));
      }
      switch (detail::classify_point(double{x}, double{y}, double{z}, min2, max2)) {
        case detail::Verdict::kNan: ++dropped_nan; continue;
        case detail::Verdict::kZero: ++dropped_zero; continue;
        case detail::Verdict::kRange: ++dropped_range; continue;
        case detail::Verdict::kKeep: break;
      }
      Point pt;
      pt.x = x;
      pt.y = y;
      pt.z = z;
      pt.lidar_id = lidar_id;
      if constexpr (kTyped) {
        if (has_intensity) pt.intensity = detail::load<float>(p + oi, false);
        if (has_ring) pt.ring = detail::load<uint16_t>(p + oring, false);
      } else {
        if (has_intensity) pt.intensity = static_cast<float>(f.intensity->read_double(p));
        if (has_ring) {
          bool bad = false;
          pt.ring = ring_value(f.ring->read_double(p), bad);
          if (bad) ++bad_ring;
        }
      }
      if (timed) {
        const std::optional<int64_t> dt =
            kTyped ? tc.from_integer(detail::load<int32_t>(p + ot, false)) : tc.dt_ns(p);
        if (!dt) return time_error(plan, index, "is not a finite time");
        if (*dt < std::numeric_limits<int32_t>::min() || *dt > std::numeric_limits<int32_t>::max()) {
          char buf[64];
          std::snprintf(buf, sizeof(buf), "is %.6g s from the sweep start, beyond +-2.1 s",
                        static_cast<double>(*dt) * 1e-9);
          return time_error(plan, index, buf);
        }
        pt.dt_ns = static_cast<int32_t>(*dt);
      }
      points.push_back(pt);
    }
  }
  CloudDecodeStats& s = out.stats;
  s.dropped_nan = dropped_nan;
  s.dropped_zero = dropped_zero;
  s.dropped_range = dropped_range;
  s.bad_ring = bad_ring;
  s.kept = points.size();
  return ok_status();
}

}  // namespace

Result<DecodedCloud> decode_cloud(const PointCloud2Msg& msg, const LidarOptions& options, uint8_t lidar_id) {
  return decode_cloud(msg, msg.data, options, lidar_id);
}

Result<DecodedCloud> decode_cloud(const PointCloud2Msg& msg, std::span<const uint8_t> bytes, const LidarOptions& options,
                                  uint8_t lidar_id) {
  SLICT_RETURN_IF_ERROR(check_options(options));
  SLICT_RETURN_IF_ERROR(check_stamp(msg.header.stamp));
  DecodedCloud out;
  out.cloud.frame_id = msg.header.frame_id;
  const Duration to_start = options.stamp_position == StampPosition::kEnd ? options.sweep_period : Duration();
  const Time start_lidar = msg.header.stamp - to_start;
  out.cloud.stamp = start_lidar + options.time_offset;
  out.stats.input_points = uint64_t{msg.width} * msg.height;
  if (msg.fields.empty() && out.stats.input_points == 0 && bytes.empty()) return out;

  SLICT_RETURN_IF_ERROR(check_sizes(msg, bytes));
  SLICT_ASSIGN_OR_RETURN(const Fields fields, access_fields(msg));
  SLICT_ASSIGN_OR_RETURN(const TimePlan plan, plan_times(msg, bytes, options));
  out.stats.time_source = plan.source;
  out.stats.time_field = plan.source == PointTimeSource::kField ? plan.field.name : "";
  out.stats.time_convention = convention_text(plan, options);
  out.stats.intensity_field = fields.intensity ? fields.intensity->name : "";
  out.stats.ring_field = fields.ring ? fields.ring->name : "";

  const TimeConverter conv{plan, msg.header.stamp, start_lidar, std::numeric_limits<int64_t>::max() / plan.unit_ns};
  SLICT_RETURN_IF_ERROR(typed_layout(fields, plan) ? read_points<true>(msg, bytes, fields, plan, conv, options, lidar_id, out)
                                                    : read_points<false>(msg, bytes, fields, plan, conv, options, lidar_id, out));
  if (plan.source == PointTimeSource::kAzimuth) {
    assign_azimuth_times(out.cloud.points, AzimuthTiming{options.spin_direction, options.sweep_period, true, 0.0});
  } else if (plan.source == PointTimeSource::kInstantaneous) {
    for (Point& p : out.cloud.points) p.dt_ns = static_cast<int32_t>(to_start.ns());
  }
  detail::finish_point_stats(out.cloud.points, out.stats);
  return out;
}

Result<ImuSample> decode_imu_sample(const ImuMsg& msg, const ImuOptions& options) {
  const char* names[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(msg.angular_velocity[i])) {
      return make_error(ErrorCode::kCorrupt, std::string("Imu angular_velocity.") + names[i] + " is not finite");
    }
    if (!std::isfinite(msg.linear_acceleration[i])) {
      return make_error(ErrorCode::kCorrupt, std::string("Imu linear_acceleration.") + names[i] + " is not finite");
    }
  }
  ImuSample s;
  s.stamp = msg.header.stamp + options.time_offset;
  s.gyro = Eigen::Vector3d(msg.angular_velocity[0], msg.angular_velocity[1], msg.angular_velocity[2]);
  s.accel = Eigen::Vector3d(msg.linear_acceleration[0], msg.linear_acceleration[1], msg.linear_acceleration[2]);
  if (options.accel_in_g) s.accel *= options.gravity;
  return s;
}

}  // namespace slict::msgs
