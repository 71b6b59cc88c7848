// Plain CDR of sensor_msgs/msg/PointCloud2 and Imu: exact bytes against a hand-laid-out body, big-endian
// bodies, round trips, and every truncation or bad header is an error.
#include <gtest/gtest.h>

#include <bit>

#include "fixture_values.hpp"
#include "slict/msgs/cdr.hpp"

namespace slict::msgs {
namespace {

using io::test::cloud_message;
using io::test::imu_message;
using io::test::kCloudCount;
using io::test::kImuCount;
using io::test::same_cloud;
using io::test::same_imu;

TEST(Cdr, PointCloud2BytesFollowTheXcdr1Layout) {
  PointCloud2Msg m;
  m.header.stamp = Time::from_sec_nsec(1, 2);
  m.header.frame_id = "ab";
  m.height = 1;
  m.width = 2;
  m.fields = {{"x", 0, PointFieldMsg::kFloat32, 1}};
  m.is_bigendian = false;
  m.point_step = 4;
  m.row_step = 8;
  m.data = {1, 2, 3, 4, 5, 6, 7, 8};
  m.is_dense = true;
  // Offsets after the 4-byte header: alignment counts from there.
  const std::vector<uint8_t> expected = {
      0x00, 0x01, 0x00, 0x00,                    // CDR_LE
      1, 0, 0, 0, 2, 0, 0, 0,                    // stamp sec, nanosec
      3, 0, 0, 0, 'a', 'b', 0, 0,                // frame_id (length counts the NUL), 1 pad
      1, 0, 0, 0, 2, 0, 0, 0,                    // height, width
      1, 0, 0, 0,                                // fields: 1
      2, 0, 0, 0, 'x', 0, 0, 0,                  //   name, 2 pad
      0, 0, 0, 0, 7, 0, 0, 0, 1, 0, 0, 0,        //   offset, datatype + 3 pad, count
      0, 0, 0, 0,                                // is_bigendian + 3 pad
      4, 0, 0, 0, 8, 0, 0, 0,                    // point_step, row_step
      8, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8,        // data
      1};                                        // is_dense
  EXPECT_EQ(encode_pointcloud2_cdr(m), expected);
  auto back = decode_pointcloud2_cdr(expected);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_TRUE(same_cloud(*back, m));
}

TEST(Cdr, ImuDoublesAlignToEightAfterTheHeader) {
  ImuMsg m = imu_message(3);
  m.header.frame_id = "a";  // 4 + 4 + 4 + 2 = 14 bytes, so 2 bytes of padding before the first double
  const std::vector<uint8_t> bytes = encode_imu_cdr(m);
  ASSERT_EQ(bytes.size(), 4u + 16u + 37u * 8u);
  double x = 0;
  std::memcpy(&x, bytes.data() + 4 + 16, sizeof(x));
  EXPECT_EQ(x, m.orientation[0]);
  auto back = decode_imu_cdr(bytes);
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(same_imu(*back, m));
}

/// Byte-swaps every field of a little-endian fixture Imu body into a big-endian one (same layout).
std::vector<uint8_t> imu_to_big_endian(std::vector<uint8_t> le, size_t frame_id_length) {
  le[1] = 0x00;
  auto swap = [&](size_t at, size_t n) { std::reverse(le.begin() + static_cast<std::ptrdiff_t>(at), le.begin() + static_cast<std::ptrdiff_t>(at + n)); };
  swap(4, 4);
  swap(8, 4);
  swap(12, 4);
  size_t at = 16 + frame_id_length + 1;
  at = 4 + ((at - 4 + 7) / 8) * 8;
  for (int k = 0; k < 37; ++k, at += 8) swap(at, 8);
  return le;
}

TEST(Cdr, ReadsBigEndianBodies) {
  const ImuMsg m = imu_message(11);
  const auto be = imu_to_big_endian(encode_imu_cdr(m), m.header.frame_id.size());
  auto back = decode_imu_cdr(be);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_TRUE(same_imu(*back, m));
}

TEST(Cdr, RoundTripsTheFixtureMessages) {
  for (int j = 0; j < kCloudCount; ++j) {
    auto back = decode_pointcloud2_cdr(encode_pointcloud2_cdr(cloud_message(j)));
    ASSERT_TRUE(back.ok());
    EXPECT_TRUE(same_cloud(*back, cloud_message(j)));
  }
  for (int i = 0; i < kImuCount; i += 17) {
    auto back = decode_imu_cdr(encode_imu_cdr(imu_message(i)));
    ASSERT_TRUE(back.ok());
    EXPECT_TRUE(same_imu(*back, imu_message(i)));
  }
}

TEST(Cdr, NegativeStampsRoundTrip) {
  ImuMsg m = imu_message(0);
  m.header.stamp = Time::from_ns(-1500000000);  // sec -2, nanosec 500000000
  auto back = decode_imu_cdr(encode_imu_cdr(m));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->header.stamp, m.header.stamp);
}

TEST(Cdr, EveryTruncationIsAnError) {
  const auto cloud = encode_pointcloud2_cdr(cloud_message(2));
  for (size_t n = 0; n < cloud.size(); ++n) {
    auto r = decode_pointcloud2_cdr(std::span(cloud).first(n));
    ASSERT_FALSE(r.ok()) << n;
    EXPECT_TRUE(r.error().code == ErrorCode::kTruncated) << n << ": " << r.error().to_string();
  }
  const auto imu = encode_imu_cdr(imu_message(2));
  for (size_t n = 0; n < imu.size(); ++n) ASSERT_FALSE(decode_imu_cdr(std::span(imu).first(n)).ok()) << n;
}

TEST(Cdr, RejectsOtherEncapsulations) {
  auto body = encode_imu_cdr(imu_message(0));
  for (const uint8_t kind : {uint8_t{0x02}, uint8_t{0x03}, uint8_t{0x07}, uint8_t{0x09}}) {
    body[1] = kind;
    auto r = decode_imu_cdr(body);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
  }
  body[0] = 0x01;
  body[1] = 0x01;
  EXPECT_FALSE(decode_imu_cdr(body).ok());
}

TEST(Cdr, HugeCountsAndMissingNulAreErrors) {
  auto body = encode_pointcloud2_cdr(cloud_message(0));
  // frame_id "velodyne": length 9 at byte 12, the NUL at byte 24.
  auto no_nul = body;
  no_nul[24] = 'x';
  auto r = decode_pointcloud2_cdr(no_nul);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kCorrupt);
  // fields count (right after height and width, at byte 36) set to 2^32-1.
  auto huge = body;
  std::fill(huge.begin() + 36, huge.begin() + 40, uint8_t{0xff});
  r = decode_pointcloud2_cdr(huge);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kTruncated);
}

}  // namespace
}  // namespace slict::msgs
