// Cross-checks with independent tools from npm: MCAP files written by @mcap/core with bodies from
// @foxglove/rosmsg2-serialization read by slict; slict's MCAP read and checked by @mcap/core
// (check_mcap.js exits non-zero on any mismatch); .db3 bags holding the npm serializer's CDR bodies.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "bag_test_util.hpp"
#include "db3_test_util.hpp"

namespace slict::io::test {
namespace {

/// Runs `node <script> <args>` from tests/io_ros2; returns the exit status, and the output in `log`.
int run_node(const std::string& script, const std::vector<std::string>& args, std::string& log) {
  std::filesystem::create_directories(test_root());
  const std::string out = (test_root() / ("node_" + script + ".log")).string();
  std::string command = "NODE_PATH='" + std::string(SLICT_NODE_PATH) + "' '" + SLICT_NODE_EXECUTABLE + "' '" +
                        SLICT_IO_ROS2_SCRIPTS + "/" + script + "'";
  for (const std::string& a : args) command += " '" + a + "'";
  const int status = std::system((command + " > '" + out + "' 2>&1").c_str());
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  log = text.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string name_of(Compression c) {
  return c == Compression::kNone ? "none" : c == Compression::kLz4 ? "lz4" : "zstd";
}

class NpmCompressions : public testing::TestWithParam<Compression> {};

TEST_P(NpmCompressions, ReadsMcapWrittenByMcapCore) {
  const std::string dir = scratch_dir("npm_mcap_" + name_of(GetParam()));
  for (const std::vector<std::string>& flags :
       {std::vector<std::string>{}, {"--topic-order"}, {"--no-chunks"}, {"--no-summary"}}) {
    std::vector<std::string> args = {dir + "/in.mcap", name_of(GetParam())};
    args.insert(args.end(), flags.begin(), flags.end());
    std::string log;
    ASSERT_EQ(run_node("make_mcap.js", args, log), 0) << log;
    auto reader = open_bag(dir + "/in.mcap");
    ASSERT_TRUE(reader.ok()) << reader.error().to_string();
    const bool scanned = !flags.empty() && flags[0] == "--no-summary";
    EXPECT_EQ((*reader)->warnings().size(), scanned ? 1u : 0u) << (flags.empty() ? "" : flags[0]);
    if (flags.empty()) {
      const std::string name = GetParam() == Compression::kNone ? "uncompressed" : name_of(GetParam());
      EXPECT_EQ((*reader)->format_name(), "mcap (" + name + " chunks)");
    }
    EXPECT_TRUE(holds_fixture(**reader)) << (flags.empty() ? "" : flags[0]);
  }
}

TEST_P(NpmCompressions, McapCoreReadsSlictsMcap) {
  const std::string path = scratch_dir("npm_check_" + name_of(GetParam())) + "/out.mcap";
  ASSERT_TRUE(write_fixture_mcap(path, GetParam(), 4096, all_messages()).ok());
  std::string log;
  EXPECT_EQ(run_node("check_mcap.js", {path, name_of(GetParam())}, log), 0) << log;
}

INSTANTIATE_TEST_SUITE_P(Compressions, NpmCompressions,
                         testing::Values(Compression::kNone, Compression::kLz4, Compression::kZstd));

TEST(Npm, CheckerFailsOnAWrongValue) {
  const std::string path = scratch_dir("npm_check_negative") + "/out.mcap";
  auto writer = create_mcap(path, Compression::kZstd, 4096);
  ASSERT_TRUE(writer.ok());
  const int imu = *(*writer)->add_topic("/imu", msgs::kImuRos2, imu_definition_ros2());
  const int points = *(*writer)->add_topic("/points", msgs::kPointCloud2Ros2, pointcloud2_definition_ros2());
  for (const FixtureMessage& m : all_messages()) {
    msgs::PointCloud2Msg cloud = cloud_message(m.index);
    if (m.topic == "/points" && m.index == 7) cloud.data[5] ^= 1;
    const auto body = m.topic == "/imu" ? encode_imu(imu_message(m.index), Encoding::kCdr)
                                        : encode_pointcloud2(cloud, Encoding::kCdr);
    ASSERT_TRUE((*writer)->write(m.topic == "/imu" ? imu : points, m.log_time, body).ok());
  }
  ASSERT_TRUE((*writer)->close().ok());
  std::string log;
  EXPECT_EQ(run_node("check_mcap.js", {path, "zstd"}, log), 1) << log;
  EXPECT_NE(log.find("body"), std::string::npos) << log;
}

struct NpmBody {
  std::string topic;
  Time log_time;
  std::vector<uint8_t> data;
};

std::vector<NpmBody> npm_bodies(const std::string& dir) {
  std::string log;
  EXPECT_EQ(run_node("make_cdr.js", {dir + "/bodies.bin"}, log), 0) << log;
  const std::vector<uint8_t> bytes = read_bytes(dir + "/bodies.bin");
  std::vector<NpmBody> out;
  for (size_t at = 0; at + 13 <= bytes.size();) {
    int64_t t = 0;
    uint32_t n = 0;
    std::memcpy(&t, bytes.data() + at + 1, 8);
    std::memcpy(&n, bytes.data() + at + 9, 4);
    if (n > bytes.size() - at - 13) break;
    out.push_back({bytes[at] == 0 ? "/imu" : "/points", Time::from_ns(t),
                   std::vector<uint8_t>(bytes.begin() + static_cast<std::ptrdiff_t>(at + 13),
                                        bytes.begin() + static_cast<std::ptrdiff_t>(at + 13 + n))});
    at += 13 + n;
  }
  return out;
}

TEST(Npm, SlictCdrIsByteIdenticalToRosmsg2Serialization) {
  const auto bodies = npm_bodies(scratch_dir("npm_cdr"));
  const auto expected = all_messages();
  ASSERT_EQ(bodies.size(), expected.size());
  for (size_t k = 0; k < bodies.size(); ++k) {
    ASSERT_EQ(bodies[k].topic, expected[k].topic);
    ASSERT_EQ(bodies[k].log_time, expected[k].log_time);
    EXPECT_EQ(bodies[k].data, fixture_body(expected[k])) << k;
    if (expected[k].topic == "/imu") {
      auto imu = decode_imu(bodies[k].data, Encoding::kCdr);
      ASSERT_TRUE(imu.ok()) << imu.error().to_string();
      EXPECT_TRUE(same_imu(*imu, imu_message(expected[k].index)));
    } else {
      auto cloud = decode_pointcloud2(bodies[k].data, Encoding::kCdr);
      ASSERT_TRUE(cloud.ok()) << cloud.error().to_string();
      EXPECT_TRUE(same_cloud(*cloud, cloud_message(expected[k].index)));
    }
  }
}

TEST(Npm, ReadsDb3HoldingRosmsg2SerializationBodies) {
  const std::string dir = scratch_dir("npm_db3");
  std::vector<Db3Message> rows;
  for (NpmBody& b : npm_bodies(dir)) rows.push_back({b.topic == "/imu" ? 1 : 2, b.log_time, std::move(b.data)});
  std::reverse(rows.begin(), rows.end());
  ASSERT_TRUE(make_db3(dir + "/bag.db3", Db3Layout::kJazzy, rows).ok());
  auto reader = open_bag(dir + "/bag.db3");
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  EXPECT_TRUE(holds_fixture(**reader));
}

}  // namespace
}  // namespace slict::io::test
