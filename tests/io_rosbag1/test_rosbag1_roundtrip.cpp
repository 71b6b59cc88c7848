// slict's ROS 1 bag writer read back by slict's reader, in every compression and chunk size.
#include <gtest/gtest.h>

#include "rosbag1_test_support.hpp"

namespace slict::io {
namespace {

class Rosbag1RoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(Rosbag1RoundTrip, FixtureReadsBackExactly) {
  const std::string path = test::tmp_path(std::string("roundtrip_") + test::compression_arg(GetParam()) + ".bag");
  test::write_fixture_bag(path, GetParam());
  auto reader = open_rosbag1(path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  EXPECT_TRUE((*reader)->warnings().empty());
  const std::string kind = GetParam() == Compression::kNone ? "uncompressed" : test::compression_arg(GetParam());
  EXPECT_EQ((*reader)->format_name(), "ros1 bag (" + kind + " chunks)");
  test::expect_fixture_bag(**reader);
}

TEST_P(Rosbag1RoundTrip, TopicFilterKeepsOrderAndCount) {
  const std::string path = test::tmp_path(std::string("filter_") + test::compression_arg(GetParam()) + ".bag");
  test::write_fixture_bag(path, GetParam());
  auto reader = open_rosbag1(path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  auto points = test::read_all(**reader, {"/points"});
  ASSERT_TRUE(points.ok());
  ASSERT_EQ(points->size(), static_cast<size_t>(fixture::kNumCloud));
  for (int j = 0; j < fixture::kNumCloud; ++j) EXPECT_EQ((*points)[static_cast<size_t>(j)].log_time, fixture::cloud_log_time(j));
  auto none = test::read_all(**reader, {"/not_in_the_bag"});
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
  // Reading twice gives the same stream.
  auto first = test::read_all(**reader);
  auto second = test::read_all(**reader);
  ASSERT_TRUE(first.ok() && second.ok());
  ASSERT_EQ(first->size(), second->size());
  for (size_t k = 0; k < first->size(); ++k) EXPECT_EQ((*first)[k].data, (*second)[k].data);
}

INSTANTIATE_TEST_SUITE_P(AllCompressions, Rosbag1RoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kBz2, Compression::kLz4),
                         [](const ::testing::TestParamInfo<Compression>& p) { return std::string(test::compression_arg(p.param)); });

TEST(Rosbag1, ChunkSizeDoesNotChangeTheStream) {
  // One message per chunk, the default, and everything in one chunk.
  for (const size_t chunk_size : {size_t{1}, size_t{768 * 1024}, size_t{64 << 20}}) {
    const std::string path = test::tmp_path("chunk_" + std::to_string(chunk_size) + ".bag");
    test::write_fixture_bag(path, Compression::kLz4, chunk_size);
    auto reader = open_rosbag1(path);
    ASSERT_TRUE(reader.ok()) << reader.error().to_string();
    test::expect_fixture_bag(**reader);
  }
}

TEST(Rosbag1, WriteOrderDoesNotMatterAndTiesKeepFileOrder) {
  const std::string path = test::tmp_path("ties.bag");
  {
    auto writer = create_rosbag1(path, Compression::kNone, 64);
    ASSERT_TRUE(writer.ok());
    auto a = (*writer)->add_topic("/a", "std_msgs/UInt8", "uint8 data\n");
    auto b = (*writer)->add_topic("/b", "std_msgs/UInt8", "uint8 data\n");
    ASSERT_TRUE(a.ok() && b.ok());
    // Times 5, 3, 3, 1, 3 written in that order; the three 3s must come out as written.
    const int64_t times[] = {5, 3, 3, 1, 3};
    for (uint8_t k = 0; k < 5; ++k) {
      const uint8_t body[1] = {k};
      ASSERT_TRUE((*writer)->write(k % 2 == 0 ? *a : *b, Time::from_sec_nsec(100, times[k]), body).ok());
    }
    ASSERT_TRUE((*writer)->close().ok());
  }
  auto reader = open_rosbag1(path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  auto messages = test::read_all(**reader);
  ASSERT_TRUE(messages.ok()) << messages.error().to_string();
  std::vector<uint8_t> order;
  for (const auto& m : *messages) order.push_back(m.data.at(0));
  EXPECT_EQ(order, (std::vector<uint8_t>{3, 1, 2, 4, 0}));
  EXPECT_EQ((*reader)->start_time(), Time::from_sec_nsec(100, 1));
  EXPECT_EQ((*reader)->end_time(), Time::from_sec_nsec(100, 5));
  const TopicInfo* a = test::find_topic(**reader, "/a");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->definition, "uint8 data\n");
}

TEST(Rosbag1, EmptyBag) {
  const std::string path = test::tmp_path("empty.bag");
  {
    auto writer = create_rosbag1(path, Compression::kBz2);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE((*writer)->add_topic("/imu", msgs::kImuRos1, "").ok());
  }  // closed by the destructor
  auto reader = open_rosbag1(path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  EXPECT_TRUE((*reader)->warnings().empty());
  ASSERT_EQ((*reader)->topics().size(), 1u);
  EXPECT_EQ((*reader)->topics()[0].message_count, 0u);
  EXPECT_EQ((*reader)->topics()[0].definition, imu_definition_ros1());  // filled in for known types
  auto messages = test::read_all(**reader);
  ASSERT_TRUE(messages.ok());
  EXPECT_TRUE(messages->empty());
}

TEST(Rosbag1, WriterRejectsBadCalls) {
  const std::string path = test::tmp_path("bad_calls.bag");
  EXPECT_FALSE(create_rosbag1(path, Compression::kZstd).ok());
  EXPECT_FALSE(create_rosbag1("/nonexistent_dir/x.bag", Compression::kNone).ok());
  auto writer = create_rosbag1(path, Compression::kNone);
  ASSERT_TRUE(writer.ok());
  auto imu = (*writer)->add_topic("/imu", msgs::kImuRos2, "");  // ROS 2 name stored as the ROS 1 one
  ASSERT_TRUE(imu.ok());
  EXPECT_EQ(*(*writer)->add_topic("/imu", msgs::kImuRos1, ""), *imu);
  EXPECT_FALSE((*writer)->add_topic("/imu", msgs::kPointCloud2Ros1, "").ok());
  EXPECT_FALSE((*writer)->add_topic("", msgs::kImuRos1, "").ok());
  const uint8_t body[1] = {0};
  EXPECT_FALSE((*writer)->write(*imu + 1, Time::from_ns(1), body).ok());
  EXPECT_FALSE((*writer)->write(-1, Time::from_ns(1), body).ok());
  EXPECT_FALSE((*writer)->write(*imu, Time::from_ns(-1), body).ok());
  EXPECT_FALSE((*writer)->write(*imu, Time::from_sec_nsec(int64_t{1} << 32, 0), body).ok());
  EXPECT_TRUE((*writer)->write(*imu, Time::from_sec_nsec(0xffffffffLL, 999999999), body).ok());
  EXPECT_TRUE((*writer)->close().ok());
  EXPECT_TRUE((*writer)->close().ok());
  EXPECT_FALSE((*writer)->write(*imu, Time::from_ns(1), body).ok());
  auto reader = open_rosbag1(path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  EXPECT_EQ((*reader)->topics()[0].type, msgs::kImuRos1);
  EXPECT_EQ((*reader)->end_time(), Time::from_sec_nsec(0xffffffffLL, 999999999));
}

TEST(Rosbag1, OpenErrorsNameTheProblem) {
  auto missing = open_rosbag1(test::tmp_path("does_not_exist.bag"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::kIo);
  const std::string v12 = test::tmp_path("v12.bag");
  const std::string text = "#ROSBAG V1.2\nsomething";
  test::write_bytes(v12, std::vector<uint8_t>(text.begin(), text.end()), text.size());
  auto old = open_rosbag1(v12);
  ASSERT_FALSE(old.ok());
  EXPECT_EQ(old.error().code, ErrorCode::kUnsupported);
  const std::string other = test::tmp_path("not_a_bag.bag");
  const std::string junk = "\x89MCAP0\r\n and more bytes";
  test::write_bytes(other, std::vector<uint8_t>(junk.begin(), junk.end()), junk.size());
  auto wrong = open_rosbag1(other);
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().code, ErrorCode::kCorrupt);
}

}  // namespace
}  // namespace slict::io
