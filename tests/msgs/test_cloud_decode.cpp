// Known-answer tests of decode_cloud() on hand-built PointCloud2 messages, one per driver convention.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cloud_builder.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace slict::msgs {
namespace {

using testing::CloudBuilder;
using testing::xyz_builder;
using F = PointFieldMsg;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const Time kStamp = Time::from_sec_nsec(100, 0);

LidarOptions open_range() {
  LidarOptions o;
  o.min_range = 0.0;
  o.max_range = 1000.0;
  return o;
}

/// Ouster OS driver layout: x y z, intensity float32 @16, t uint32 ns @20, reflectivity uint16 @24,
/// ring uint16 @26, point_step 48.
CloudBuilder ouster_builder() {
  CloudBuilder b = xyz_builder();
  b.field("intensity", F::kFloat32, 16).field("t", F::kUint32, 20).field("reflectivity", F::kUint16, 24);
  b.field("ring", F::kUint16, 26).point_step(48).stamp(kStamp);
  return b;
}

TEST(CloudDecode, OusterTIsNanosecondsFromTheHeader) {
  const PointCloud2Msg msg = ouster_builder()
                                 .point({1, 2, 3, 10, 0, 7, 0})
                                 .point({4, 5, 6, 20, 50000000, 8, 1})
                                 .point({7, 8, 9, 30, 99999999, 9, 63})
                                 .build();
  const Result<DecodedCloud> r = decode_cloud(msg, open_range(), 3);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const PointCloud& c = r->cloud;
  EXPECT_EQ(c.stamp, kStamp);
  EXPECT_EQ(c.frame_id, "lidar");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.points[0].dt_ns, 0);
  EXPECT_EQ(c.points[1].dt_ns, 50000000);
  EXPECT_EQ(c.points[2].dt_ns, 99999999);
  EXPECT_FLOAT_EQ(c.points[1].x, 4.0f);
  EXPECT_FLOAT_EQ(c.points[2].z, 9.0f);
  EXPECT_FLOAT_EQ(c.points[1].intensity, 20.0f);  // "intensity" wins over "reflectivity"
  EXPECT_EQ(c.points[2].ring, 63);
  EXPECT_EQ(c.points[0].lidar_id, 3);
  EXPECT_EQ(r->stats.time_field, "t");
  EXPECT_EQ(r->stats.time_convention, "uint32 ns relative");
  EXPECT_EQ(r->stats.time_source, PointTimeSource::kField);
  EXPECT_EQ(r->stats.intensity_field, "intensity");
  EXPECT_EQ(r->stats.ring_field, "ring");
  EXPECT_EQ(r->stats.rings, 3u);
  EXPECT_EQ(r->stats.time_min.ns(), 0);
  EXPECT_EQ(r->stats.time_max.ns(), 99999999);
  EXPECT_EQ(r->stats.time_span().ns(), 99999999);
}

TEST(CloudDecode, TimeOffsetMovesTheStampNotTheOffsets) {
  const PointCloud2Msg msg = ouster_builder().point({1, 0, 0, 0, 1000, 0, 0}).build();
  LidarOptions o = open_range();
  o.time_offset = Duration::milliseconds(-20);
  const Result<DecodedCloud> r = decode_cloud(msg, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->cloud.stamp, kStamp - Duration::milliseconds(20));
  EXPECT_EQ(r->cloud.points[0].dt_ns, 1000);
}

CloudBuilder velodyne_builder() {
  // velodyne_pointcloud PointXYZIRT: x y z (16 bytes), intensity float32 @16, ring uint16 @20, time float32 @24.
  CloudBuilder b = xyz_builder();
  b.field("intensity", F::kFloat32, 16).field("ring", F::kUint16, 20).field("time", F::kFloat32, 24).point_step(32);
  return b;
}

TEST(CloudDecode, VelodyneTimeIsSecondsFromTheHeader) {
  const PointCloud2Msg msg =
      velodyne_builder().stamp(kStamp).point({1, 0, 0, 5, 0, 0.0}).point({0, 1, 0, 5, 1, 0.025}).build();
  const Result<DecodedCloud> r = decode_cloud(msg, open_range());
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ(r->cloud.stamp, kStamp);
  EXPECT_EQ(r->cloud.points[0].dt_ns, 0);
  EXPECT_NEAR(r->cloud.points[1].dt_ns, 25000000, 4);  // float32 0.025 s is 25 ms within 1 ns
  EXPECT_EQ(r->stats.time_convention, "float32 s relative");
}

TEST(CloudDecode, EndStampedCloudMovesToTheSweepStart) {
  // An end-stamped Velodyne cloud: times are negative offsets from the header (the last point at 0).
  const Time header = Time::from_sec_nsec(100, 100000000);
  const PointCloud2Msg msg = velodyne_builder()
                                 .stamp(header)
                                 .point({1, 0, 0, 5, 0, -0.1})
                                 .point({0, 1, 0, 5, 0, -0.05})
                                 .point({-1, 0, 0, 5, 0, 0.0})
                                 .build();
  LidarOptions o = open_range();
  o.stamp_position = StampPosition::kEnd;
  o.sweep_period = Duration::milliseconds(100);
  const Result<DecodedCloud> r = decode_cloud(msg, o);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ(r->cloud.stamp, Time::from_sec_nsec(100, 0));
  EXPECT_NEAR(r->cloud.points[0].dt_ns, 0, 4);
  EXPECT_NEAR(r->cloud.points[1].dt_ns, 50000000, 4);
  EXPECT_EQ(r->cloud.points[2].dt_ns, 100000000);
  // The absolute time of each point is unchanged by the move.
  EXPECT_NEAR(static_cast<double>(r->cloud.point_time(1).ns()), static_cast<double>((header - Duration::milliseconds(50)).ns()), 4);
}

TEST(CloudDecode, EndStampedOusterWithTFromTheSweepStart) {
  // NTU VIRAL's Ouster driver: the header names the sweep end, t counts ns from the sweep start.
  const Time header = Time::from_sec_nsec(100, 100000000);
  const PointCloud2Msg msg = ouster_builder()
                                 .stamp(header)
                                 .point({1, 0, 0, 0, 0, 0, 0})
                                 .point({0, 1, 0, 0, 50000000, 0, 1})
                                 .point({-1, 0, 0, 0, 99999999, 0, 2})
                                 .build();
  LidarOptions o = open_range();
  o.stamp_position = StampPosition::kEnd;
  o.sweep_period = Duration::milliseconds(100);
  o.time_reference = PointTimeReference::kSweepStart;
  const Result<DecodedCloud> r = decode_cloud(msg, o);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ(r->cloud.stamp, Time::from_sec_nsec(100, 0));
  EXPECT_EQ(r->cloud.points[0].dt_ns, 0);
  EXPECT_EQ(r->cloud.points[1].dt_ns, 50000000);
  EXPECT_EQ(r->cloud.points[2].dt_ns, 99999999);
  EXPECT_EQ(r->stats.time_convention, "uint32 ns from sweep start");

  // The same cloud read as offsets from the (end) header puts every point a sweep late.
  o.time_reference = PointTimeReference::kRelative;
  const Result<DecodedCloud> late = decode_cloud(msg, o);
  ASSERT_TRUE(late.ok()) << late.error().to_string();
  EXPECT_EQ(late->cloud.points[0].dt_ns, 100000000);

  // A start-stamped cloud reads the same either way.
  o.stamp_position = StampPosition::kStart;
  for (PointTimeReference ref : {PointTimeReference::kRelative, PointTimeReference::kSweepStart}) {
    o.time_reference = ref;
    const Result<DecodedCloud> s = decode_cloud(msg, o);
    ASSERT_TRUE(s.ok()) << s.error().to_string();
    EXPECT_EQ(s->cloud.stamp, header);
    EXPECT_EQ(s->cloud.points[2].dt_ns, 99999999);
  }
}

TEST(CloudDecode, AbsoluteFloat64TimestampsAreDetected) {
  // Hesai / Robosense: "timestamp" float64, absolute Unix seconds. Binary fractions are exact in float64.
  const Time header = Time::from_sec_nsec(1700000000, 500000000);
  CloudBuilder b = xyz_builder();
  b.field("intensity", F::kUint8, 12).field("timestamp", F::kFloat64, 16).field("ring", F::kUint16, 24).stamp(header);
  b.point({1, 0, 0, 200, 1700000000.5, 0}).point({2, 0, 0, 100, 1700000000.5625, 1}).point({3, 0, 0, 0, 1700000000.59375, 2});
  const Result<DecodedCloud> r = decode_cloud(b.build(), open_range());
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ(r->cloud.stamp, header);
  EXPECT_EQ(r->cloud.points[0].dt_ns, 0);
  EXPECT_EQ(r->cloud.points[1].dt_ns, 62500000);
  EXPECT_EQ(r->cloud.points[2].dt_ns, 93750000);
  EXPECT_FLOAT_EQ(r->cloud.points[0].intensity, 200.0f);
  EXPECT_EQ(r->stats.time_convention, "float64 s absolute");
}

TEST(CloudDecode, AbsoluteTimesBeforeTheHeaderAreNegative) {
  const Time header = Time::from_sec_nsec(1700000000, 0);
  CloudBuilder b = xyz_builder();
  b.field("timestamp", F::kFloat64, 16).stamp(header).point({1, 0, 0, 1699999999.75});
  const Result<DecodedCloud> r = decode_cloud(b.build(), open_range());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->cloud.points[0].dt_ns, -250000000);
  EXPECT_EQ(r->stats.time_min.ns(), -250000000);
}

TEST(CloudDecode, AbsoluteTimesInFloat32AreRejected) {
  CloudBuilder b = velodyne_builder();
  b.stamp(Time::from_sec_nsec(1700000000, 0)).point({1, 0, 0, 0, 0, 1700000000.0});
  const Result<DecodedCloud> r = decode_cloud(b.build(), open_range());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("absolute times in float32"), std::string::npos) << r.error().message;
}

TEST(CloudDecode, ForcedReferenceOverridesAuto) {
  // Small absolute values read as absolute when told: times are then far from the header -> error.
  CloudBuilder b = velodyne_builder();
  b.stamp(kStamp).point({1, 0, 0, 0, 0, 0.01});
  LidarOptions o = open_range();
  o.time_reference = PointTimeReference::kAbsolute;
  o.time_field = "time";
  const Result<DecodedCloud> r = decode_cloud(b.build(), o);
  ASSERT_FALSE(r.ok());  // float32 absolute
  o.time_reference = PointTimeReference::kRelative;
  ASSERT_TRUE(decode_cloud(b.build(), o).ok());
}

TEST(CloudDecode, LivoxOffsetTimeIsNanoseconds) {
  CloudBuilder b = xyz_builder();
  b.field("intensity", F::kFloat32, 12).field("tag", F::kUint8, 16).field("line", F::kUint8, 17);
  b.field("offset_time", F::kUint32, 20).point_step(24).stamp(kStamp);
  b.point({10, 1, 0, 3, 0, 5, 12345}).point({10, -1, 0, 4, 0, 2, 98765432});
  const Result<DecodedCloud> r = decode_cloud(b.build(), open_range());
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ(r->cloud.points[0].dt_ns, 12345);
  EXPECT_EQ(r->cloud.points[1].dt_ns, 98765432);
  EXPECT_EQ(r->cloud.points[0].ring, 5);  // Livox "line" as the ring
  EXPECT_EQ(r->stats.ring_field, "line");
  EXPECT_EQ(r->stats.time_field, "offset_time");
}

TEST(CloudDecode, TimeUnitAndFieldOverrides) {
  // livox_ros_driver2 style: "timestamp" float64 holding absolute nanoseconds; "t" present as well.
  CloudBuilder b = xyz_builder();
  b.field("t", F::kUint32, 12).field("timestamp", F::kFloat64, 16).stamp(Time::from_ns(1700000000000000000));
  b.point({1, 0, 0, 777, 1700000000000000000.0 + 4096.0});  // exactly representable
  LidarOptions o = open_range();
  EXPECT_EQ(decode_cloud(b.build(), o)->cloud.points[0].dt_ns, 777);  // auto takes "t" first
  o.time_field = "timestamp";
  o.time_unit = PointTimeUnit::kNanoseconds;
  const Result<DecodedCloud> r = decode_cloud(b.build(), o);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_NEAR(r->cloud.points[0].dt_ns, 4096, 512);  // 1.7e18 ns in float64 has a 256 ns step
  EXPECT_EQ(r->stats.time_convention, "float64 ns absolute");
  // Read as seconds (the name's default) the values are 1.7e9 s off: an error that says what to check.
  o.time_unit = PointTimeUnit::kAuto;
  const Result<DecodedCloud> wrong = decode_cloud(b.build(), o);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.error().message.find("time_unit"), std::string::npos) << wrong.error().message;
  EXPECT_NE(wrong.error().message.find("point 0"), std::string::npos) << wrong.error().message;
}

TEST(CloudDecode, MicrosecondsAndMillisecondsUnits) {
  CloudBuilder b = xyz_builder();
  b.field("t", F::kInt32, 12).stamp(kStamp).point({1, 0, 0, 2500});
  LidarOptions o = open_range();
  o.time_unit = PointTimeUnit::kMicroseconds;
  EXPECT_EQ(decode_cloud(b.build(), o)->cloud.points[0].dt_ns, 2500000);
  o.time_unit = PointTimeUnit::kMilliseconds;
  const Result<DecodedCloud> ms = decode_cloud(b.build(), o);
  ASSERT_FALSE(ms.ok());  // 2.5 s does not fit dt_ns
}

TEST(CloudDecode, UnknownTimeFieldNameNeedsAUnit) {
  CloudBuilder b = xyz_builder();
  b.field("time_us", F::kUint32, 12).stamp(kStamp).point({1, 0, 0, 10});
  LidarOptions o = open_range();
  o.time_field = "time_us";
  const Result<DecodedCloud> r = decode_cloud(b.build(), o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("set time_unit"), std::string::npos) << r.error().message;
  o.time_unit = PointTimeUnit::kMicroseconds;
  EXPECT_EQ(decode_cloud(b.build(), o)->cloud.points[0].dt_ns, 10000);
}

TEST(CloudDecode, Float64CoordinatesAndBigEndianGiveTheSameCloud) {
  auto build = [](bool big) {
    CloudBuilder b;
    b.field("x", F::kFloat64, 0).field("y", F::kFloat64, 8).field("z", F::kFloat64, 16);
    b.field("intensity", F::kUint16, 24).field("ring", F::kUint8, 26).field("t", F::kUint32, 28);
    b.point_step(32).big_endian(big).stamp(kStamp);
    b.point({1.25, -2.5, 3.75, 65000, 7, 123456}).point({-10.125, 0.5, 0.0625, 3, 0, 99000000});
    return b.build();
  };
  const Result<DecodedCloud> little = decode_cloud(build(false), open_range());
  const Result<DecodedCloud> big = decode_cloud(build(true), open_range());
  ASSERT_TRUE(little.ok() && big.ok());
  EXPECT_NE(build(false).data, build(true).data);
  ASSERT_EQ(big->cloud.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const Point& a = little->cloud.points[i];
    const Point& b = big->cloud.points[i];
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    EXPECT_EQ(a.z, b.z);
    EXPECT_EQ(a.intensity, b.intensity);
    EXPECT_EQ(a.ring, b.ring);
    EXPECT_EQ(a.dt_ns, b.dt_ns);
  }
  EXPECT_FLOAT_EQ(big->cloud.points[0].x, 1.25f);
  EXPECT_FLOAT_EQ(big->cloud.points[1].z, 0.0625f);
  EXPECT_FLOAT_EQ(big->cloud.points[0].intensity, 65000.0f);
  EXPECT_EQ(big->cloud.points[0].ring, 7);
  EXPECT_EQ(big->cloud.points[1].dt_ns, 99000000);
}

TEST(CloudDecode, IntensityFallbacksAndTypes) {
  CloudBuilder refl = xyz_builder();
  refl.field("reflectivity", F::kUint16, 12).field("signal", F::kUint16, 14).field("t", F::kUint32, 16);
  refl.stamp(kStamp).point({1, 0, 0, 4000, 9, 0});
  const Result<DecodedCloud> a = decode_cloud(refl.build(), open_range());
  ASSERT_TRUE(a.ok());
  EXPECT_FLOAT_EQ(a->cloud.points[0].intensity, 4000.0f);
  EXPECT_EQ(a->stats.intensity_field, "reflectivity");

  CloudBuilder sig = xyz_builder();
  sig.field("signal", F::kInt16, 12).field("t", F::kUint32, 16).stamp(kStamp).point({1, 0, 0, -3, 0});
  EXPECT_FLOAT_EQ(decode_cloud(sig.build(), open_range())->cloud.points[0].intensity, -3.0f);

  CloudBuilder none = xyz_builder();
  none.field("t", F::kUint32, 12).stamp(kStamp).point({1, 0, 0, 0});
  const Result<DecodedCloud> c = decode_cloud(none.build(), open_range());
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->cloud.points[0].intensity, 0.0f);
  EXPECT_EQ(c->stats.intensity_field, "");
  EXPECT_EQ(c->cloud.points[0].ring, Point::kNoRing);
  EXPECT_EQ(c->stats.rings, 0u);

  CloudBuilder u8 = xyz_builder();
  u8.field("intensity", F::kUint8, 12).field("t", F::kUint32, 16).stamp(kStamp).point({1, 0, 0, 255, 0});
  EXPECT_FLOAT_EQ(decode_cloud(u8.build(), open_range())->cloud.points[0].intensity, 255.0f);
}

TEST(CloudDecode, RingValuesOutsideTheRangeAreCounted) {
  CloudBuilder b = xyz_builder();
  b.field("channel", F::kFloat32, 12).field("t", F::kUint32, 16).stamp(kStamp);
  b.point({1, 0, 0, 5, 0}).point({1, 0, 0, 1.5, 0}).point({1, 0, 0, -1, 0}).point({1, 0, 0, 65535, 0});
  const Result<DecodedCloud> r = decode_cloud(b.build(), open_range());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->stats.ring_field, "channel");
  EXPECT_EQ(r->cloud.points[0].ring, 5);
  EXPECT_EQ(r->cloud.points[1].ring, Point::kNoRing);
  EXPECT_EQ(r->cloud.points[2].ring, Point::kNoRing);
  EXPECT_EQ(r->cloud.points[3].ring, Point::kNoRing);  // 65535 is "no ring", not an error
  EXPECT_EQ(r->stats.bad_ring, 2u);
  EXPECT_EQ(r->stats.kept, 4u);
}

TEST(CloudDecode, OrganisedCloudDropsNanAndZeroPointsAndCountsThem) {
  // 2 rows x 4 columns, Ouster style: no return = zeros, some drivers write NaN.
  CloudBuilder b = ouster_builder().rows(2);
  b.point({1, 0, 0, 1, 0, 0, 0}).point({0, 0, 0, 0, 25000000, 0, 0}).point({kNaN, 0, 0, 0, 50000000, 0, 0});
  b.point({0, 1, 0, 1, 75000000, 0, 0});
  b.point({2, 0, 0, 1, 0, 0, 1}).point({0, kNaN, 0, 1, 25000000, 0, 1}).point({0, 0, 0, 0, 50000000, 0, 1});
  b.point({0, 0, std::numeric_limits<double>::infinity(), 1, 75000000, 0, 1});
  const PointCloud2Msg msg = b.build();
  ASSERT_EQ(msg.height, 2u);
  ASSERT_EQ(msg.width, 4u);
  const Result<DecodedCloud> r = decode_cloud(msg, open_range());
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ(r->stats.input_points, 8u);
  EXPECT_EQ(r->stats.kept, 3u);
  EXPECT_EQ(r->stats.dropped_zero, 2u);
  EXPECT_EQ(r->stats.dropped_nan, 3u);
  EXPECT_EQ(r->stats.dropped_range, 0u);
  EXPECT_EQ(r->stats.kept + r->stats.dropped_nan + r->stats.dropped_zero + r->stats.dropped_range,
            r->stats.input_points);
  ASSERT_EQ(r->cloud.size(), 3u);
  EXPECT_EQ(r->cloud.points[1].dt_ns, 75000000);  // row 0, column 3
  EXPECT_EQ(r->cloud.points[2].ring, 1);
}

TEST(CloudDecode, RowPaddingIsSkipped) {
  PointCloud2Msg msg = ouster_builder().rows(2).point({1, 0, 0, 0, 0, 0, 0}).point({2, 0, 0, 0, 10, 0, 1}).build();
  // Re-pack with row_step = point_step + 16 (padding at the end of each row).
  PointCloud2Msg padded = msg;
  padded.row_step = msg.row_step + 16;
  padded.data.assign(size_t{padded.row_step} * 2, 0xEE);
  for (uint32_t r = 0; r < 2; ++r) {
    std::copy(msg.data.begin() + r * msg.row_step, msg.data.begin() + (r + 1) * msg.row_step,
              padded.data.begin() + r * padded.row_step);
  }
  const Result<DecodedCloud> d = decode_cloud(padded, open_range());
  ASSERT_TRUE(d.ok()) << d.error().to_string();
  ASSERT_EQ(d->cloud.size(), 2u);
  EXPECT_FLOAT_EQ(d->cloud.points[1].x, 2.0f);
  EXPECT_EQ(d->cloud.points[1].dt_ns, 10);
}

TEST(CloudDecode, RangeFilterCountsDroppedPoints) {
  CloudBuilder b = ouster_builder();
  b.point({0.3, 0, 0, 0, 0, 0, 0}).point({0, 5, 0, 0, 0, 0, 0}).point({0, 0, -20, 0, 0, 0, 0}).point({3, 4, 0, 0, 0, 0, 0});
  LidarOptions o;
  o.min_range = 1.0;
  o.max_range = 10.0;
  const Result<DecodedCloud> r = decode_cloud(b.build(), o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->stats.dropped_range, 2u);
  EXPECT_EQ(r->stats.kept, 2u);
  EXPECT_FLOAT_EQ(r->cloud.points[1].x, 3.0f);  // range exactly 5
}

TEST(CloudDecode, MissingTimeFieldFollowsTheOption) {
  CloudBuilder b = xyz_builder();
  b.field("intensity", F::kFloat32, 12).stamp(kStamp);
  b.point({1, 0, 0, 0}).point({0, 1, 0, 0}).point({-1, 0, 0, 0}).point({0, -1, 0, 0});
  const PointCloud2Msg msg = b.build();
  LidarOptions o = open_range();
  o.missing_time = MissingPointTime::kError;
  const Result<DecodedCloud> err = decode_cloud(msg, o);
  ASSERT_FALSE(err.ok());
  EXPECT_NE(err.error().message.find("no per-point time field"), std::string::npos);
  EXPECT_NE(err.error().message.find("x:float32@0 y:float32@4 z:float32@8 intensity:float32@12"), std::string::npos)
      << err.error().message;

  o.missing_time = MissingPointTime::kInstantaneous;
  const Result<DecodedCloud> inst = decode_cloud(msg, o);
  ASSERT_TRUE(inst.ok());
  for (const Point& p : inst->cloud.points) EXPECT_EQ(p.dt_ns, 0);
  EXPECT_EQ(inst->stats.time_source, PointTimeSource::kInstantaneous);
  o.stamp_position = StampPosition::kEnd;  // the points are at the header instant = the sweep end
  const Result<DecodedCloud> inst_end = decode_cloud(msg, o);
  EXPECT_EQ(inst_end->cloud.stamp, kStamp - o.sweep_period);
  EXPECT_EQ(inst_end->cloud.points[2].dt_ns, o.sweep_period.ns());
  o.stamp_position = StampPosition::kStart;

  // Azimuth: ccw from the first point (azimuth 0), 0.1 s per turn -> 0, 25, 50, 75 ms.
  o.missing_time = MissingPointTime::kAzimuth;
  const Result<DecodedCloud> az = decode_cloud(msg, o);
  ASSERT_TRUE(az.ok());
  EXPECT_EQ(az->stats.time_source, PointTimeSource::kAzimuth);
  EXPECT_EQ(az->cloud.points[0].dt_ns, 0);
  EXPECT_EQ(az->cloud.points[1].dt_ns, 25000000);
  EXPECT_EQ(az->cloud.points[2].dt_ns, 50000000);
  EXPECT_EQ(az->cloud.points[3].dt_ns, 75000000);
  o.spin_direction = SpinDirection::kClockwise;  // the points then come in reverse time order
  const Result<DecodedCloud> cw = decode_cloud(msg, o);
  EXPECT_EQ(cw->cloud.points[1].dt_ns, 75000000);
  EXPECT_EQ(cw->cloud.points[3].dt_ns, 25000000);
}

TEST(CloudDecode, TimeFieldNoneIgnoresAPresentField) {
  const PointCloud2Msg msg = ouster_builder().point({1, 0, 0, 0, 5000, 0, 0}).build();
  LidarOptions o = open_range();
  o.time_field = "none";
  o.missing_time = MissingPointTime::kInstantaneous;
  const Result<DecodedCloud> r = decode_cloud(msg, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->cloud.points[0].dt_ns, 0);
  EXPECT_EQ(r->stats.time_field, "");
}

Error decode_error(const PointCloud2Msg& msg) {
  const Result<DecodedCloud> r = decode_cloud(msg, open_range());
  EXPECT_FALSE(r.ok());
  return r.ok() ? Error{} : r.error();
}

TEST(CloudDecode, UnknownLayoutsNameTheFieldsFound) {
  CloudBuilder no_x;
  no_x.field("a", F::kFloat32, 0).field("y", F::kFloat32, 4).field("z", F::kFloat32, 8).point_step(12).point({1, 2, 3});
  const Error e1 = decode_error(no_x.build());
  EXPECT_NE(e1.message.find("no field 'x'"), std::string::npos) << e1.message;
  EXPECT_NE(e1.message.find("a:float32@0 y:float32@4 z:float32@8 (point_step 12)"), std::string::npos) << e1.message;

  CloudBuilder int_x;
  int_x.field("x", F::kInt16, 0).field("y", F::kFloat32, 4).field("z", F::kFloat32, 8).point_step(12).point({1, 2, 3});
  const Error e2 = decode_error(int_x.build());
  EXPECT_NE(e2.message.find("'x' is int16"), std::string::npos) << e2.message;

  CloudBuilder short_step = xyz_builder();
  short_step.point_step(10).point({1, 2, 3});
  const Error e3 = decode_error(short_step.build());
  EXPECT_NE(e3.message.find("reaches past point_step 10"), std::string::npos) << e3.message;

  PointCloud2Msg mismatch = xyz_builder().point({1, 2, 3}).build();
  mismatch.data.pop_back();
  const Error e4 = decode_error(mismatch);
  EXPECT_NE(e4.message.find("data has 31 bytes"), std::string::npos) << e4.message;

  PointCloud2Msg small_row = xyz_builder().point({1, 2, 3}).point({4, 5, 6}).build();
  small_row.row_step = 40;
  small_row.data.resize(40);
  const Error e5 = decode_error(small_row);
  EXPECT_NE(e5.message.find("row_step 40 is below width 2 x point_step 32"), std::string::npos) << e5.message;

  PointCloud2Msg zero_step = xyz_builder().point({1, 2, 3}).build();
  zero_step.point_step = 0;
  EXPECT_NE(decode_error(zero_step).message.find("point_step 0"), std::string::npos);

  CloudBuilder bad_type = xyz_builder();
  bad_type.field("t", 9, 12).point({1, 2, 3, 0});
  const Error e6 = decode_error(bad_type.build());
  EXPECT_NE(e6.message.find("'t' has an unknown datatype 9"), std::string::npos) << e6.message;
  EXPECT_NE(e6.message.find("t:datatype 9@12"), std::string::npos) << e6.message;
  EXPECT_EQ(e6.code, ErrorCode::kUnsupported);
}

TEST(CloudDecode, EmptyCloudsDecodeToNothing) {
  PointCloud2Msg empty;
  empty.header.stamp = kStamp;
  const Result<DecodedCloud> a = decode_cloud(empty, open_range());
  ASSERT_TRUE(a.ok());
  EXPECT_TRUE(a->cloud.empty());
  EXPECT_EQ(a->cloud.stamp, kStamp);
  const Result<DecodedCloud> b = decode_cloud(ouster_builder().build(), open_range());  // fields, no points
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->stats.input_points, 0u);
  // fuzz_dds_sensors: width 0 with 4 G rows of row_step 0 is a consistent empty layout; the decoder used to
  // visit every empty row (28 s under ASan for a 203-byte sample; the seed is in tools/fuzz/corpus). Only
  // the result can be checked here: nothing, and no error.
  PointCloud2Msg rows = ouster_builder().build();
  rows.width = 0;
  rows.height = std::numeric_limits<uint32_t>::max();
  rows.row_step = 0;
  rows.data.clear();
  const Result<DecodedCloud> c = decode_cloud(rows, open_range());
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  EXPECT_TRUE(c->cloud.empty());
  EXPECT_EQ(c->stats.input_points, 0u);
}

TEST(CloudDecode, ImuSample) {
  ImuMsg msg;
  msg.header.stamp = kStamp;
  msg.angular_velocity[0] = 0.1;
  msg.angular_velocity[2] = -0.3;
  msg.linear_acceleration[1] = 0.5;
  msg.linear_acceleration[2] = 1.0;
  ImuOptions o;
  o.time_offset = Duration::milliseconds(3);
  Result<ImuSample> s = decode_imu_sample(msg, o);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->stamp, kStamp + Duration::milliseconds(3));
  EXPECT_EQ(s->gyro, Eigen::Vector3d(0.1, 0, -0.3));
  EXPECT_EQ(s->accel, Eigen::Vector3d(0, 0.5, 1.0));
  o.accel_in_g = true;
  s = decode_imu_sample(msg, o);
  EXPECT_DOUBLE_EQ(s->accel.z(), o.gravity);
  EXPECT_DOUBLE_EQ(s->accel.y(), 0.5 * o.gravity);
  EXPECT_EQ(s->gyro, Eigen::Vector3d(0.1, 0, -0.3));  // gyro is never scaled
  msg.linear_acceleration[1] = kNaN;
  s = decode_imu_sample(msg, o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("linear_acceleration.y"), std::string::npos);
  msg.linear_acceleration[1] = 0;
  msg.angular_velocity[2] = std::numeric_limits<double>::infinity();
  s = decode_imu_sample(msg, o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("angular_velocity.z"), std::string::npos);
}

TEST(CloudDecode, DescribeFields) {
  CloudBuilder b = xyz_builder();
  b.field("intensity", F::kUint8, 12).big_endian();
  PointCloud2Msg m = b.build();
  m.fields[3].count = 2;
  EXPECT_EQ(describe_fields(m), "x:float32@0 y:float32@4 z:float32@8 intensity:uint8[2]@12 (point_step 32, big-endian)");
  EXPECT_EQ(describe_fields(PointCloud2Msg{}), "none (point_step 0)");
}

}  // namespace
}  // namespace slict::msgs
