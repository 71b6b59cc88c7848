// make_pointcloud2 -> (ROS 1 / CDR bytes ->) decode_cloud round trips for every layout the writer has.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <tuple>

#include "slict/io/msg_encoding.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace slict::io {
namespace {

using F = msgs::PointFieldMsg;

/// A spinning-lidar-like cloud: 16 rings, times 0..99.9 ms, integer intensities (exact in any type).
PointCloud make_cloud(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coord(-40.0, 40.0);
  PointCloud c;
  c.stamp = Time::from_sec_nsec(1700000123, 456789012);
  c.frame_id = "os_sensor";
  for (size_t i = 0; i < n; ++i) {
    Point p;
    p.x = static_cast<float>(coord(rng));
    p.y = static_cast<float>(coord(rng));
    p.z = static_cast<float>(coord(rng) / 8.0);
    if (std::fabs(p.x) < 1.0f) p.x += 2.0f;  // keep every point beyond 1 m
    p.intensity = static_cast<float>(i % 200);
    p.ring = static_cast<uint16_t>(i % 16);
    p.dt_ns = static_cast<int32_t>(i * 99900000 / n);
    c.points.push_back(p);
  }
  return c;
}

LidarOptions decode_options(const msgs::CloudLayout& layout) {
  LidarOptions o;
  o.min_range = 0.0;
  o.max_range = 1000.0;
  o.stamp_position = layout.stamp_position;
  o.sweep_period = layout.sweep_period;
  if (layout.time == msgs::CloudTimeConvention::kNone) o.missing_time = MissingPointTime::kInstantaneous;
  return o;
}

/// Largest time error the field's type allows (float32 seconds below 0.2 s: < 8 ns; float64 Unix
/// seconds: 2.4e-7 s resolution).
int32_t time_tolerance_ns(msgs::CloudTimeConvention t) {
  switch (t) {
    case msgs::CloudTimeConvention::kVelodyneTime: return 8;
    case msgs::CloudTimeConvention::kHesaiTimestamp: return 240;
    default: return 0;
  }
}

void expect_round_trip(const PointCloud& in, const msgs::CloudLayout& layout, const msgs::PointCloud2Msg& msg) {
  const Result<msgs::DecodedCloud> out = msgs::decode_cloud(msg, decode_options(layout));
  ASSERT_TRUE(out.ok()) << out.error().to_string();
  const PointCloud& c = out->cloud;
  EXPECT_EQ(c.stamp, in.stamp);
  EXPECT_EQ(c.frame_id, in.frame_id);
  ASSERT_EQ(c.size(), in.size());
  EXPECT_EQ(out->stats.kept + out->stats.dropped_nan, out->stats.input_points);
  const int32_t tol = time_tolerance_ns(layout.time);
  for (size_t i = 0; i < c.size(); ++i) {
    const Point& a = in.points[i];
    const Point& b = c.points[i];
    ASSERT_EQ(a.x, b.x) << i;
    ASSERT_EQ(a.y, b.y) << i;
    ASSERT_EQ(a.z, b.z) << i;
    if (layout.intensity_datatype != 0) {
      ASSERT_EQ(a.intensity, b.intensity) << i;
    }
    if (layout.ring) {
      ASSERT_EQ(a.ring, b.ring) << i;
    }
    if (layout.time == msgs::CloudTimeConvention::kNone) {
      const int32_t instant = layout.stamp_position == StampPosition::kEnd ? static_cast<int32_t>(layout.sweep_period.ns()) : 0;
      ASSERT_EQ(b.dt_ns, instant) << i;
    } else {
      ASSERT_NEAR(a.dt_ns, b.dt_ns, tol) << i;
    }
  }
}

class RoundTrip : public ::testing::TestWithParam<std::tuple<msgs::CloudTimeConvention, bool, bool, uint8_t>> {};

TEST_P(RoundTrip, DecodeGivesBackTheCloud) {
  const auto [time, xyz64, big, intensity] = GetParam();
  msgs::CloudLayout layout;
  layout.time = time;
  layout.xyz_float64 = xyz64;
  layout.big_endian = big;
  layout.intensity_datatype = intensity;
  const PointCloud in = make_cloud(500, 7);
  const Result<msgs::PointCloud2Msg> msg = msgs::make_pointcloud2(in, layout);
  ASSERT_TRUE(msg.ok()) << msg.error().to_string();
  EXPECT_EQ(msg->is_bigendian, big);
  EXPECT_EQ(msg->data.size(), size_t{msg->row_step} * msg->height);
  expect_round_trip(in, layout, *msg);
  // Through both wire formats as well.
  for (Encoding e : {Encoding::kRos1, Encoding::kCdr}) {
    const Result<msgs::PointCloud2Msg> wire = decode_pointcloud2(encode_pointcloud2(*msg, e), e);
    ASSERT_TRUE(wire.ok()) << wire.error().to_string();
    expect_round_trip(in, layout, *wire);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, RoundTrip,
    ::testing::Combine(::testing::Values(msgs::CloudTimeConvention::kOusterT, msgs::CloudTimeConvention::kVelodyneTime,
                                         msgs::CloudTimeConvention::kLivoxOffsetTime, msgs::CloudTimeConvention::kHesaiTimestamp,
                                         msgs::CloudTimeConvention::kNone),
                       ::testing::Bool(), ::testing::Bool(),
                       ::testing::Values(uint8_t{F::kFloat32}, uint8_t{F::kUint8}, uint8_t{F::kUint16},
                                         uint8_t{F::kFloat64}, uint8_t{0})));

TEST(RoundTripLayout, OrganisedCloudsArePaddedWithNanPoints) {
  msgs::CloudLayout layout;
  layout.height = 16;
  layout.padding = 12;
  const PointCloud in = make_cloud(250, 3);  // 16 rows x 16 columns = 256: 6 padding points
  const Result<msgs::PointCloud2Msg> msg = msgs::make_pointcloud2(in, layout);
  ASSERT_TRUE(msg.ok());
  EXPECT_EQ(msg->height, 16u);
  EXPECT_EQ(msg->width, 16u);
  EXPECT_FALSE(msg->is_dense);
  const Result<msgs::DecodedCloud> out = msgs::decode_cloud(*msg, decode_options(layout));
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->stats.input_points, 256u);
  EXPECT_EQ(out->stats.dropped_nan, 6u);
  expect_round_trip(in, layout, *msg);
}

TEST(RoundTripLayout, EndStampedFloatTimes) {
  msgs::CloudLayout layout;
  layout.time = msgs::CloudTimeConvention::kVelodyneTime;
  layout.stamp_position = StampPosition::kEnd;
  layout.sweep_period = Duration::milliseconds(100);
  const PointCloud in = make_cloud(300, 5);
  const Result<msgs::PointCloud2Msg> msg = msgs::make_pointcloud2(in, layout);
  ASSERT_TRUE(msg.ok());
  EXPECT_EQ(msg->header.stamp, in.stamp + Duration::milliseconds(100));
  expect_round_trip(in, layout, *msg);
}

TEST(RoundTripLayout, UnsignedTimeFieldsRejectNegativeOffsets) {
  msgs::CloudLayout layout;
  layout.time = msgs::CloudTimeConvention::kOusterT;
  layout.stamp_position = StampPosition::kEnd;  // every offset from the header would be negative
  const Result<msgs::PointCloud2Msg> msg = msgs::make_pointcloud2(make_cloud(10, 1), layout);
  ASSERT_FALSE(msg.ok());
  EXPECT_NE(msg.error().message.find("point 0"), std::string::npos) << msg.error().message;
  layout.intensity_datatype = 42;
  layout.stamp_position = StampPosition::kStart;
  EXPECT_FALSE(msgs::make_pointcloud2(make_cloud(10, 1), layout).ok());
}

TEST(RoundTripLayout, EndStampedOusterCountingFromTheSweepStart) {
  msgs::CloudLayout layout;
  layout.time = msgs::CloudTimeConvention::kOusterT;
  layout.stamp_position = StampPosition::kEnd;
  layout.relative_to_sweep_start = true;  // NTU VIRAL's driver
  layout.sweep_period = Duration::milliseconds(100);
  const PointCloud in = make_cloud(300, 6);
  const Result<msgs::PointCloud2Msg> msg = msgs::make_pointcloud2(in, layout);
  ASSERT_TRUE(msg.ok()) << msg.error().to_string();
  EXPECT_EQ(msg->header.stamp, in.stamp + Duration::milliseconds(100));
  LidarOptions o = decode_options(layout);
  o.time_reference = PointTimeReference::kSweepStart;
  const Result<msgs::DecodedCloud> out = msgs::decode_cloud(*msg, o);
  ASSERT_TRUE(out.ok()) << out.error().to_string();
  EXPECT_EQ(out->cloud.stamp, in.stamp);
  ASSERT_EQ(out->cloud.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) EXPECT_EQ(out->cloud.points[i].dt_ns, in.points[i].dt_ns) << i;
}

TEST(RoundTripLayout, FieldNamesFollowTheDrivers) {
  const PointCloud in = make_cloud(4, 1);
  auto names = [&](msgs::CloudTimeConvention t) {
    msgs::CloudLayout layout;
    layout.time = t;
    layout.intensity_datatype = F::kUint8;
    const Result<msgs::PointCloud2Msg> msg = msgs::make_pointcloud2(in, layout);
    EXPECT_TRUE(msg.ok());
    std::string s;
    if (!msg.ok()) return s;
    for (const msgs::PointFieldMsg& f : msg->fields) s += f.name + ":" + msgs::datatype_name(f.datatype) + " ";
    return s;
  };
  EXPECT_EQ(names(msgs::CloudTimeConvention::kOusterT), "x:float32 y:float32 z:float32 intensity:uint8 ring:uint16 t:uint32 ");
  EXPECT_EQ(names(msgs::CloudTimeConvention::kVelodyneTime), "x:float32 y:float32 z:float32 intensity:uint8 ring:uint16 time:float32 ");
  EXPECT_EQ(names(msgs::CloudTimeConvention::kLivoxOffsetTime),
            "x:float32 y:float32 z:float32 intensity:uint8 ring:uint16 offset_time:uint32 ");
  EXPECT_EQ(names(msgs::CloudTimeConvention::kHesaiTimestamp),
            "x:float32 y:float32 z:float32 intensity:uint8 ring:uint16 timestamp:float64 ");
  EXPECT_EQ(names(msgs::CloudTimeConvention::kNone), "x:float32 y:float32 z:float32 intensity:uint8 ring:uint16 ");
}

TEST(RoundTripLayout, ImuMessage) {
  ImuSample s;
  s.stamp = Time::from_sec_nsec(12, 345);
  s.gyro = Eigen::Vector3d(0.1, -0.2, 0.3);
  s.accel = Eigen::Vector3d(0.0, 0.2, 9.81);
  const msgs::ImuMsg msg = msgs::make_imu_msg(s, "imu_link");
  EXPECT_EQ(msg.header.frame_id, "imu_link");
  EXPECT_EQ(msg.orientation_covariance[0], -1.0);
  const Result<ImuSample> back = msgs::decode_imu_sample(msg, ImuOptions());
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->stamp, s.stamp);
  EXPECT_EQ(back->gyro, s.gyro);
  EXPECT_EQ(back->accel, s.accel);
}

}  // namespace
}  // namespace slict::io
