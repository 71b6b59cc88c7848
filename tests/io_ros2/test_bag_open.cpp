// open_bag(): the reader is chosen by the first bytes, whatever the file is called.
#include <gtest/gtest.h>

#include "bag_test_util.hpp"
#include "db3_test_util.hpp"

namespace slict::io::test {
namespace {

TEST(OpenBag, DispatchesByContentNotByName) {
  const std::string dir = scratch_dir("open_bag");
  ASSERT_TRUE(write_fixture_mcap(dir + "/mcap_named.db3", Compression::kLz4, 4096, all_messages()).ok());
  std::vector<Db3Message> rows;
  for (const FixtureMessage& m : all_messages()) rows.push_back({m.topic == "/imu" ? 1 : 2, m.log_time, fixture_body(m)});
  ASSERT_TRUE(make_db3(dir + "/db3_named.bag", Db3Layout::kHumble, rows).ok());
  {
    auto writer = create_rosbag1(dir + "/ros1_named.mcap", Compression::kNone);
    ASSERT_TRUE(writer.ok()) << writer.error().to_string();
    const int topic = *(*writer)->add_topic("/imu", msgs::kImuRos1, imu_definition_ros1());
    ASSERT_TRUE((*writer)->write(topic, imu_log_time(0), encode_imu(imu_message(0), Encoding::kRos1)).ok());
    ASSERT_TRUE((*writer)->close().ok());
  }
  auto mcap = open_bag(dir + "/mcap_named.db3");
  ASSERT_TRUE(mcap.ok()) << mcap.error().to_string();
  EXPECT_EQ((*mcap)->format_name(), "mcap (lz4 chunks)");
  EXPECT_TRUE(holds_fixture(**mcap));
  auto db3 = open_bag(dir + "/db3_named.bag");
  ASSERT_TRUE(db3.ok()) << db3.error().to_string();
  EXPECT_EQ((*db3)->format_name(), "ros2 sqlite3");
  EXPECT_TRUE(holds_fixture(**db3));
  auto ros1 = open_bag(dir + "/ros1_named.mcap");
  ASSERT_TRUE(ros1.ok()) << ros1.error().to_string();
  EXPECT_NE((*ros1)->format_name().find("ros1"), std::string::npos) << (*ros1)->format_name();
  ASSERT_EQ((*ros1)->topics().size(), 1u);
  EXPECT_EQ((*ros1)->topics()[0].encoding, Encoding::kRos1);
}

TEST(OpenBag, UnknownContentNamesTheFirstBytes) {
  const std::string dir = scratch_dir("open_bag_unknown");
  const uint8_t bytes[] = {'P', 'K', 0x03, 0x04, 'h', 'i', 0xff};
  write_bytes(dir + "/x.bag", bytes);
  auto r = open_bag(dir + "/x.bag");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
  EXPECT_NE(r.error().message.find("PK\\x03\\x04hi\\xff"), std::string::npos) << r.error().message;
  write_bytes(dir + "/empty.bag", std::span<const uint8_t>());
  r = open_bag(dir + "/empty.bag");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("empty file"), std::string::npos);
  r = open_bag(dir + "/missing.bag");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kNotFound);
}

}  // namespace
}  // namespace slict::io::test
