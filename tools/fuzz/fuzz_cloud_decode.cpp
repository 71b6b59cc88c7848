// libFuzzer target: decode_cloud() on PointCloud2 messages whose layout (fields, types, offsets, sizes,
// byte order) and conventions (time field, unit, reference, stamp position, missing time, ranges) come
// from the input. Whatever decodes must satisfy the decode contract (counts add up, every kept point
// finite and in range, times inside the reported span) and survive make_pointcloud2 -> decode again;
// a broken check traps.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>

#include "slict/msgs/cloud_decode.hpp"

namespace {

using slict::LidarOptions;
using slict::msgs::PointCloud2Msg;

/// Reads bytes off the front of the input; zeros once it runs out.
class Bytes {
 public:
  explicit Bytes(std::span<const uint8_t> d) : d_(d) {}
  uint8_t u8() { return pos_ < d_.size() ? d_[pos_++] : 0; }
  uint16_t u16() { return static_cast<uint16_t>(u8() | (u8() << 8)); }
  uint32_t u32() { return u16() | (static_cast<uint32_t>(u16()) << 16); }
  int64_t i64() {
    const uint64_t lo = u32();
    return static_cast<int64_t>(lo | (static_cast<uint64_t>(u32()) << 32));
  }
  std::span<const uint8_t> rest() { return d_.subspan(std::min(pos_, d_.size())); }

 private:
  std::span<const uint8_t> d_;
  size_t pos_ = 0;
};

const char* const kNames[] = {"x", "y", "z", "intensity", "t", "time", "timestamp", "offset_time",
                              "ring", "reflectivity", "channel", "line", "signal", "q"};

PointCloud2Msg make_message(Bytes& in) {
  PointCloud2Msg m;
  const uint8_t nfields = in.u8() % 10;
  const uint8_t flags = in.u8();
  m.is_bigendian = (flags & 1) != 0;
  for (uint8_t i = 0; i < nfields; ++i) {
    slict::msgs::PointFieldMsg f;
    f.name = kNames[in.u8() % (sizeof(kNames) / sizeof(kNames[0]))];
    f.datatype = in.u8() % 10;
    f.offset = in.u8();
    f.count = in.u8() % 3;
    m.fields.push_back(f);
  }
  m.height = in.u8() % 5;
  m.width = in.u8() % 64;
  m.point_step = in.u8();
  m.row_step = m.width * m.point_step + ((flags & 2) != 0 ? in.u8() % 8 : 0);
  if ((flags & 4) != 0) m.row_step = in.u16();  // an arbitrary row_step
  m.header.stamp = slict::Time::from_ns(in.i64());
  const std::span<const uint8_t> rest = in.rest();
  m.data.assign(rest.begin(), rest.end());
  if ((flags & 8) == 0) m.data.resize(size_t{m.row_step} * m.height);  // usually the size matches
  return m;
}

LidarOptions make_options(Bytes& in) {
  LidarOptions o;
  const uint8_t a = in.u8(), b = in.u8();
  const char* fields[] = {"auto", "none", "t", "time", "timestamp", "offset_time", "q", "x"};
  o.time_field = fields[a % 8];
  o.time_unit = static_cast<slict::PointTimeUnit>((a >> 3) % 5);
  o.time_reference = static_cast<slict::PointTimeReference>(a >> 6);  // all four
  o.missing_time = static_cast<slict::MissingPointTime>(b % 3);
  o.stamp_position = static_cast<slict::StampPosition>((b >> 2) % 2);
  o.spin_direction = static_cast<slict::SpinDirection>((b >> 3) % 2);
  o.min_range = (b >> 4) % 4 * 0.5;
  o.max_range = 1.0 + (b >> 6) * 100.0;
  o.time_offset = slict::Duration::nanoseconds(static_cast<int8_t>(in.u8()) * 1000000);
  return o;
}

void check(const slict::msgs::DecodedCloud& d, const LidarOptions& o) {
  const slict::msgs::CloudDecodeStats& s = d.stats;
  if (s.kept + s.dropped_nan + s.dropped_zero + s.dropped_range != s.input_points) __builtin_trap();
  if (s.kept != d.cloud.size()) __builtin_trap();
  for (const slict::Point& p : d.cloud.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) __builtin_trap();
    const double x = p.x, y = p.y, z = p.z;
    const double r = std::sqrt(x * x + y * y + z * z);
    // Coordinates are rounded to float after the range test: allow that rounding.
    if (r < o.min_range * (1 - 1e-6) || r > o.max_range * (1 + 1e-6)) __builtin_trap();
    if (p.dt_ns < s.time_min.ns() || p.dt_ns > s.time_max.ns()) __builtin_trap();
  }
}

void round_trip(const slict::msgs::DecodedCloud& d, uint8_t choice) {
  slict::msgs::CloudLayout layout;
  layout.time = static_cast<slict::msgs::CloudTimeConvention>(choice % 5);
  layout.big_endian = (choice & 8) != 0;
  layout.xyz_float64 = (choice & 16) != 0;
  const auto msg = slict::msgs::make_pointcloud2(d.cloud, layout);
  if (!msg.ok()) return;  // e.g. negative offsets in an unsigned time field
  LidarOptions o;
  o.min_range = 0;
  o.max_range = 1e30;
  o.missing_time = slict::MissingPointTime::kInstantaneous;
  const auto again = slict::msgs::decode_cloud(*msg, o);
  if (!again.ok()) {
    // Absolute float64 times far from the stamp may not fit; anything else must decode.
    if (layout.time != slict::msgs::CloudTimeConvention::kHesaiTimestamp) __builtin_trap();
    return;
  }
  if (again->cloud.size() != d.cloud.size()) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Bytes in(std::span<const uint8_t>(data, size));
  const LidarOptions options = make_options(in);
  const uint8_t layout_choice = in.u8();
  const PointCloud2Msg msg = make_message(in);
  const auto decoded = slict::msgs::decode_cloud(msg, options);
  if (!decoded.ok()) return 0;
  check(*decoded, options);
  round_trip(*decoded, layout_choice);
  return 0;
}
