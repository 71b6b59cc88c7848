// Cross-checks with an independent implementation, Debian's python3-rosbag (rosbag_fixture.py):
// bags it writes read by slict, bags slict writes read and checked by it, and its unclosed bags.
#include <gtest/gtest.h>

#include "rosbag1_test_support.hpp"

namespace slict::io {
namespace {

class Rosbag1Python : public ::testing::TestWithParam<Compression> {
 protected:
  void SetUp() override {
    if (!test::python_rosbag_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import rosbag";
  }
  std::string name(const std::string& what) const {
    return test::tmp_path("python_" + what + "_" + test::compression_arg(GetParam()) + ".bag");
  }
};

TEST_P(Rosbag1Python, ReadsBagsRosbagWrote) {
  const std::string path = name("written");
  ASSERT_EQ(test::run_fixture("write " + path + " " + test::compression_arg(GetParam())), 0);
  auto reader = open_rosbag1(path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  EXPECT_TRUE((*reader)->warnings().empty());
  const std::string kind = GetParam() == Compression::kNone ? "uncompressed" : test::compression_arg(GetParam());
  EXPECT_EQ((*reader)->format_name(), "ros1 bag (" + kind + " chunks)");
  test::expect_fixture_bag(**reader);  // includes: our encoding of each decoded body equals genpy's bytes
}

TEST_P(Rosbag1Python, RosbagReadsBagsSlictWrote) {
  const std::string path = name("slict");
  test::write_fixture_bag(path, GetParam());
  EXPECT_EQ(test::run_fixture("check " + path + " " + test::compression_arg(GetParam())), 0);
}

TEST_P(Rosbag1Python, RosbagReadsSlictBagsWithDefaultChunks) {
  const std::string path = name("slict_default_chunks");
  test::write_fixture_bag(path, GetParam(), 768 * 1024);
  EXPECT_EQ(test::run_fixture("check " + path + " " + test::compression_arg(GetParam())), 0);
}

TEST_P(Rosbag1Python, ReadsAnUnclosedBagByScanning) {
  const std::string path = name("unclosed");
  ASSERT_EQ(test::run_fixture("write " + path + " " + test::compression_arg(GetParam()) + " --unclosed"), 0);
  auto reader = open_rosbag1(path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  ASSERT_FALSE((*reader)->warnings().empty());
  EXPECT_NE((*reader)->warnings()[0].find("index_pos 0"), std::string::npos) << (*reader)->warnings()[0];
  test::expect_fixture_bag(**reader);
}

TEST_P(Rosbag1Python, ReadsABagCopiedWhileAChunkWasOpen) {
  const std::string path = name("open_chunk");
  ASSERT_EQ(test::run_fixture("write " + path + " " + test::compression_arg(GetParam()) + " --open-chunk"), 0);
  auto reader = open_rosbag1(path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  ASSERT_FALSE((*reader)->warnings().empty());
  if (GetParam() == Compression::kNone) {
    // The open chunk's records lie uncompressed in the file: scanning recovers every message.
    test::expect_fixture_bag(**reader);
    return;
  }
  // A partial compressed stream cannot be read (bz2 holds it all in its compressor; lz4 leaves part of it
  // on disk, where the scan stops and says so): the closed chunks are read.
  for (size_t k = 1; k < (*reader)->warnings().size(); ++k) {
    EXPECT_NE((*reader)->warnings()[k].find("byte offset"), std::string::npos) << (*reader)->warnings()[k];
  }
  uint64_t counted = 0;
  for (const TopicInfo& t : (*reader)->topics()) counted += t.message_count;
  EXPECT_GT(counted, 0u);
  EXPECT_LT(counted, static_cast<uint64_t>(fixture::kNumImu + fixture::kNumCloud));
  auto messages = test::read_all(**reader);
  ASSERT_TRUE(messages.ok()) << messages.error().to_string();
  EXPECT_EQ(messages->size(), counted);
  for (const auto& m : *messages) {
    if (m.topic == "/imu") {
      auto imu = decode_imu(m.data, Encoding::kRos1);
      ASSERT_TRUE(imu.ok());
      const auto i = static_cast<int>((imu->header.stamp - fixture::imu_stamp(0)).ns() / fixture::kImuPeriodNs);
      test::expect_imu_equal(*imu, fixture::make_imu(i));
      EXPECT_EQ(m.log_time, fixture::imu_log_time(i));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllCompressions, Rosbag1Python,
                         ::testing::Values(Compression::kNone, Compression::kBz2, Compression::kLz4),
                         [](const ::testing::TestParamInfo<Compression>& p) { return std::string(test::compression_arg(p.param)); });

}  // namespace
}  // namespace slict::io
