// dds::CdrSample / encode_cdr (the fuzzers' view of bytes from the network) and the findings of the DDS
// fuzzers: samples survive encoding and decoding field for field; what Cyclone would drop, or what slict
// refuses to hand to Cyclone's decoder, is an error, never a crash.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "slict/dds/cdr_sample.hpp"
#include "slict/dds/convert.hpp"
#include "slict/dds/keyframe_codec.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace slict::dds {
namespace {

std::vector<uint8_t> corpus_file(const std::string& target, const std::string& name) {
  std::ifstream in(std::string(SLICT_SOURCE_DIR) + "/tools/fuzz/corpus/" + target + "/" + name, std::ios::binary);
  EXPECT_TRUE(in.good()) << target << "/" << name;
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!bytes.empty()) bytes.erase(bytes.begin());  // the fuzzers' selector byte
  return bytes;
}

TEST(CdrSample, AnImuSampleSurvivesEncodingAndDecoding) {
  ImuSample s;
  s.stamp = Time::from_ns(1'700'000'000'123'456'789);
  s.gyro = {0.25, -0.5, 3.0};
  s.accel = {-1.0, 0.125, 9.75};
  const msgs::ImuMsg msg = msgs::make_imu_msg(s, "imu_link");
  const ImuDds sample = to_dds(msg);
  const std::vector<uint8_t> cdr = encode_cdr(sample);
  ASSERT_GE(cdr.size(), 4u);
  EXPECT_EQ(cdr[1], 0x01);  // little-endian plain CDR
  EXPECT_EQ(cdr.size() % 4, 0u);
  CdrSample<ImuDds> back;
  ASSERT_TRUE(back.decode(cdr).ok());
  EXPECT_STREQ(back.get().header.frame_id, "imu_link");
  EXPECT_EQ(from_dds(back.get().header.stamp), s.stamp);
  EXPECT_EQ(back.get().angular_velocity.z, 3.0);
  EXPECT_EQ(back.get().linear_acceleration.y, 0.125);
}

TEST(CdrSample, AKeyframeInEitherCloudEncodingSurvivesEncodingAndDecoding) {
  auto cloud = std::make_shared<PointCloud>();
  cloud->stamp = Time::from_ns(5'000'000'000);
  for (int i = 0; i < 50; ++i) cloud->points.push_back(Point{float(i) * 0.1f, 2.0f, -1.0f, float(i), i * 1000, 3, 0});
  Keyframe kf;
  kf.id = 12;
  kf.robot_id = 3;
  kf.stamp = cloud->stamp;
  kf.cloud_body = cloud;
  for (auto encoding : {KeyframeCloudEncoding::kPlain, KeyframeCloudEncoding::kQuantizedZstd}) {
    auto view = KeyframeView::create(kf, "odom", encoding);
    ASSERT_TRUE(view.ok());
    CdrSample<KeyframeDds> back;
    ASSERT_TRUE(back.decode(encode_cdr((*view)->msg)).ok());
    auto decoded = from_dds(back.get());
    ASSERT_TRUE(decoded.ok()) << decoded.error().to_string();
    ASSERT_EQ(decoded->keyframe.cloud_body->size(), 50u);
    EXPECT_EQ(decoded->keyframe.id, 12u);
    EXPECT_EQ(decoded->keyframe.robot_id, 3u);
    EXPECT_NEAR(decoded->keyframe.cloud_body->points[49].x, 4.9f, 1e-3f);
  }
}

TEST(CdrSample, TruncatedAndForeignHeadersAreRefused) {
  CdrSample<ImuDds> s;
  EXPECT_FALSE(s.decode({}).ok());
  const std::vector<uint8_t> header_only = {0x00, 0x01, 0x00, 0x00};
  EXPECT_FALSE(s.decode(header_only).ok());  // an empty body (fuzz_dds_sensors: null arguments, UBSan)
  const std::vector<uint8_t> parameter_list = {0x00, 0x03, 0x00, 0x00, 0, 0, 0, 0};
  const Status st = s.decode(parameter_list);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("sensor_msgs::msg::dds_::Imu_"), std::string::npos) << st.error().message;
  // Every byte of a good sample removed from its end: refused, never read past the end.
  ImuDds imu{};
  imu.header.frame_id = const_cast<char*>("imu");
  const std::vector<uint8_t> good = encode_cdr(imu);
  for (size_t n = 4; n + 4 < good.size(); ++n) {
    std::vector<uint8_t> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    cut[3] = 0;  // no declared padding
    EXPECT_FALSE(s.decode(cut).ok()) << n << " bytes";
  }
}

// fuzz_dds_sensors' finding: an Imu sample with an XCDR2 big-endian header made Cyclone 0.10.2's
// dds_stream_normalize read (and, in the fuzzer's heap, write) past the end of the body. XCDR2 is refused
// before Cyclone sees it.
TEST(CdrSample, Xcdr2IsRefusedBeforeCycloneNormalisesIt) {
  const std::vector<uint8_t> finding = corpus_file("fuzz_dds_sensors", "imu_xcdr2_big_endian");
  ASSERT_GE(finding.size(), 4u);
  EXPECT_EQ(finding[0], 0x00);
  EXPECT_EQ(finding[1], 0x10);  // XCDR2, big-endian
  CdrSample<ImuDds> s;
  EXPECT_FALSE(s.decode(finding).ok());
  std::vector<uint8_t> little = finding;
  little[1] = 0x11;
  EXPECT_FALSE(s.decode(little).ok());
}

TEST(CdrSample, TheSeedsOfTheDdsFuzzersDecode) {
  CdrSample<KeyframeDds> kf;
  for (const char* name : {"keyframe_plain", "keyframe_zstd"}) {
    ASSERT_TRUE(kf.decode(corpus_file("fuzz_dds_keyframe", name)).ok()) << name;
    EXPECT_TRUE(from_dds(kf.get()).ok()) << name;
  }
  CdrSample<CorrectionDds> c;
  ASSERT_TRUE(c.decode(corpus_file("fuzz_dds_keyframe", "correction")).ok());
  EXPECT_TRUE(from_dds(c.get()).ok());
  CdrSample<PointCloud2Dds> cloud;
  ASSERT_TRUE(cloud.decode(corpus_file("fuzz_dds_sensors", "cloud_ouster")).ok());
  EXPECT_EQ(cloud.get().width, 96u);
}

}  // namespace
}  // namespace slict::dds
