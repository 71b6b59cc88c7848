// libFuzzer target: sensor_msgs/PointCloud2 and Imu samples as slict_odometry receives them over DDS. The
// CDR is decoded the way a Cyclone reader does (cdr_sample.hpp), then handed to the component's own
// conversions: the cloud's layout and buffer (dds::layout_of, dds::cloud_bytes) to msgs::decode_cloud with
// one of several lidar conventions, the Imu through dds::from_dds to msgs::decode_imu_sample. What decodes
// must hold: every kept point finite, inside the range limits, counts that add up, a finite IMU sample.
// Selector byte: bit 0 Imu (else PointCloud2); bits 1-3 the lidar conventions.
#include <cmath>

#include "fuzz_dds.hpp"
#include "slict/dds/cdr_sample.hpp"
#include "slict/dds/convert.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace {

using slict::fuzz::require;

slict::LidarOptions lidar_options(uint8_t variant) {
  slict::LidarOptions o;
  switch (variant % 6) {
    case 0: break;  // the defaults: time field "auto", a missing time is an error
    case 1: o.time_field = "none"; o.missing_time = slict::MissingPointTime::kAzimuth; break;
    case 2: o.missing_time = slict::MissingPointTime::kInstantaneous; o.stamp_position = slict::StampPosition::kEnd; break;
    case 3: o.time_field = "t"; o.time_unit = slict::PointTimeUnit::kNanoseconds; break;
    case 4: o.time_field = "timestamp"; o.time_reference = slict::PointTimeReference::kAbsolute; break;
    default: o.kind = slict::LidarKind::kSolidState; o.min_range = 0; o.max_range = 1e3; break;
  }
  return o;
}

void check_cloud(std::span<const uint8_t> cdr, uint8_t variant) {
  slict::dds::CdrSample<slict::dds::PointCloud2Dds> sample;
  if (!sample.decode(cdr).ok()) return;
  const slict::dds::PointCloud2Dds& m = sample.get();
  const slict::LidarOptions o = lidar_options(variant);
  auto decoded = slict::msgs::decode_cloud(slict::dds::layout_of(m), slict::dds::cloud_bytes(m), o, 0);
  if (!decoded.ok()) return;
  const slict::msgs::CloudDecodeStats& s = decoded->stats;
  require(s.kept == decoded->cloud.size());
  require(s.kept + s.dropped_nan + s.dropped_zero + s.dropped_range == s.input_points);
  for (const slict::Point& p : decoded->cloud.points) {
    require(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    const double x = p.x, y = p.y, z = p.z;
    const double r = std::sqrt(x * x + y * y + z * z);
    require(r >= o.min_range * (1 - 1e-6) - 1e-6 && r <= o.max_range * (1 + 1e-6) + 1e-6);
  }
}

void check_imu(std::span<const uint8_t> cdr) {
  slict::dds::CdrSample<slict::dds::ImuDds> sample;
  if (!sample.decode(cdr).ok()) return;
  const slict::ImuOptions o;
  auto decoded = slict::msgs::decode_imu_sample(slict::dds::from_dds(sample.get()), o);
  if (!decoded.ok()) return;
  require(decoded->gyro.allFinite() && decoded->accel.allFinite());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  slict::fuzz::DdsInput in;
  if (!slict::fuzz::split_input(data, size, in)) return 0;
  if (in.selector & 1) {
    check_imu(in.cdr);
  } else {
    check_cloud(in.cdr, static_cast<uint8_t>(in.selector >> 1));
  }
  return 0;
}
