// Damaged ROS 1 bags: a missing or cut index is recovered by scanning (with a warning); truncation at
// any offset, random byte corruption and hostile size fields end in an Error or in a consistent
// read, never a crash, a hang or a giant allocation.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <tuple>

#include "rosbag1_test_support.hpp"

namespace slict::io {
namespace {

using MessageKey = std::tuple<std::string, int64_t>;

/// A small bag (40 IMU messages, 3 clouds, 2 KiB chunks) so sweeps over every offset stay fast.
std::map<MessageKey, std::vector<uint8_t>> write_small_bag(const std::string& path, Compression compression) {
  std::map<MessageKey, std::vector<uint8_t>> bodies;
  auto writer = create_rosbag1(path, compression, 2048);
  EXPECT_TRUE(writer.ok());
  const int imu = *(*writer)->add_topic("/imu", msgs::kImuRos1, imu_definition_ros1());
  const int points = *(*writer)->add_topic("/points", msgs::kPointCloud2Ros1, pointcloud2_definition_ros1());
  for (int i = 0; i < 40; ++i) {
    auto body = encode_imu(fixture::make_imu(i), Encoding::kRos1);
    EXPECT_TRUE((*writer)->write(imu, fixture::imu_log_time(i), body).ok());
    bodies[{"/imu", fixture::imu_log_time(i).ns()}] = body;
  }
  for (int j = 0; j < 3; ++j) {
    auto body = encode_pointcloud2(fixture::make_cloud(j), Encoding::kRos1);
    EXPECT_TRUE((*writer)->write(points, fixture::cloud_log_time(j), body).ok());
    bodies[{"/points", fixture::cloud_log_time(j).ns()}] = body;
  }
  EXPECT_TRUE((*writer)->close().ok());
  return bodies;
}

size_t find_bytes(const std::vector<uint8_t>& bytes, const std::string& pattern, size_t from = 0) {
  const auto it = std::search(bytes.begin() + static_cast<std::ptrdiff_t>(from), bytes.end(), pattern.begin(), pattern.end());
  return it == bytes.end() ? std::string::npos : static_cast<size_t>(it - bytes.begin());
}

uint64_t index_pos_of(const std::vector<uint8_t>& bytes) {
  const size_t at = find_bytes(bytes, "index_pos=");
  uint64_t pos = 0;
  std::memcpy(&pos, bytes.data() + at + 10, 8);
  return pos;
}

struct Outcome {
  bool opened = false;
  bool read_ok = false;
  size_t delivered = 0;
  uint64_t counted = 0;
  std::string error;
};

/// Opens and reads everything, decoding each body; checks each delivered body against `bodies` when given.
Outcome open_and_read(const std::string& path, const std::map<MessageKey, std::vector<uint8_t>>* bodies) {
  Outcome out;
  auto reader = open_rosbag1(path);
  if (!reader.ok()) {
    out.error = reader.error().message;
    return out;
  }
  out.opened = true;
  for (const TopicInfo& t : (*reader)->topics()) out.counted += t.message_count;
  Status status = (*reader)->read({}, [&](const Message& m) {
    ++out.delivered;
    if (msgs::is_imu_type(m.topic->type)) (void)decode_imu(m.data, m.topic->encoding);
    if (msgs::is_pointcloud2_type(m.topic->type)) (void)decode_pointcloud2(m.data, m.topic->encoding);
    if (bodies != nullptr) {
      const auto it = bodies->find({m.topic->name, m.log_time.ns()});
      EXPECT_TRUE(it != bodies->end() && std::equal(it->second.begin(), it->second.end(), m.data.begin(), m.data.end()))
          << path << ": delivered a message that was not written";
    }
    return ok_status();
  });
  out.read_ok = status.ok();
  if (!status.ok()) out.error = status.error().message;
  return out;
}

class Rosbag1Damage : public ::testing::TestWithParam<Compression> {
 protected:
  std::string name(const std::string& what) const {
    return test::tmp_path("damage_" + what + "_" + test::compression_arg(GetParam()) + ".bag");
  }
};

TEST_P(Rosbag1Damage, CutIndexIsRecoveredByScanning) {
  const std::string path = name("full");
  const auto bodies = write_small_bag(path, GetParam());
  const auto bytes = test::read_bytes(path);
  const uint64_t index_pos = index_pos_of(bytes);
  ASSERT_GT(index_pos, 4117u);
  ASSERT_LT(index_pos, bytes.size());
  // Cut inside the index, and exactly at it (index_pos then lies at the end of the file).
  for (const uint64_t cut : {index_pos + 10, index_pos}) {
    const std::string cut_path = name("cut_index");
    test::write_bytes(cut_path, bytes, cut);
    auto reader = open_rosbag1(cut_path);
    ASSERT_TRUE(reader.ok()) << reader.error().to_string();
    ASSERT_FALSE((*reader)->warnings().empty());
    EXPECT_NE((*reader)->warnings()[0].find("scanning"), std::string::npos);
    const Outcome outcome = open_and_read(cut_path, &bodies);
    EXPECT_TRUE(outcome.read_ok) << outcome.error;
    EXPECT_EQ(outcome.delivered, bodies.size());
    EXPECT_EQ(outcome.counted, bodies.size());
  }
}

TEST_P(Rosbag1Damage, ScanRecoversTheFixtureExactly) {
  const std::string path = name("fixture");
  test::write_fixture_bag(path, GetParam());
  auto bytes = test::read_bytes(path);
  const uint64_t index_pos = index_pos_of(bytes);
  const std::string cut_path = name("fixture_cut");
  test::write_bytes(cut_path, bytes, index_pos + 3);
  auto reader = open_rosbag1(cut_path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  EXPECT_FALSE((*reader)->warnings().empty());
  test::expect_fixture_bag(**reader);
}

TEST_P(Rosbag1Damage, TruncationAtAnyOffset) {
  const std::string path = name("trunc_src");
  const auto bodies = write_small_bag(path, GetParam());
  const auto bytes = test::read_bytes(path);
  const uint64_t index_pos = index_pos_of(bytes);
  const std::string cut_path = name("trunc");
  size_t opened = 0;
  for (size_t n = 0; n < bytes.size(); n += (n < 4200 ? 61 : 23)) {
    test::write_bytes(cut_path, bytes, n);
    const Outcome outcome = open_and_read(cut_path, &bodies);
    if (!outcome.opened) {
      EXPECT_FALSE(outcome.error.empty());
      EXPECT_LT(n, 4117u) << "only a cut bag header makes open fail: " << outcome.error;
      continue;
    }
    ++opened;
    // Scanning keeps only whole chunks, so what open counts is exactly what read delivers.
    ASSERT_TRUE(outcome.read_ok) << "cut at " << n << ": " << outcome.error;
    EXPECT_EQ(outcome.delivered, outcome.counted) << "cut at " << n;
    if (n >= index_pos) {
      EXPECT_EQ(outcome.delivered, bodies.size()) << "cut at " << n;
    }
  }
  EXPECT_GT(opened, 100u);
}

TEST_P(Rosbag1Damage, RandomCorruptionNeverCrashes) {
  const std::string path = name("corrupt_src");
  const auto bodies = write_small_bag(path, GetParam());
  const auto bytes = test::read_bytes(path);
  std::mt19937 rng(1234u + static_cast<unsigned>(GetParam()));
  std::uniform_int_distribution<size_t> where(0, bytes.size() - 1);
  std::uniform_int_distribution<int> how_many(1, 8);
  std::uniform_int_distribution<int> value(0, 255);
  const std::string bad_path = name("corrupt");
  size_t errors = 0;
  for (int trial = 0; trial < 300; ++trial) {
    auto damaged = bytes;
    for (int k = how_many(rng); k > 0; --k) damaged[where(rng)] = static_cast<uint8_t>(value(rng));
    test::write_bytes(bad_path, damaged, damaged.size());
    const Outcome outcome = open_and_read(bad_path, nullptr);
    if (!outcome.opened || !outcome.read_ok) {
      ++errors;
      EXPECT_FALSE(outcome.error.empty());
      continue;
    }
    EXPECT_EQ(outcome.delivered, outcome.counted) << "trial " << trial;
  }
  EXPECT_GT(errors, 0u);
}

TEST_P(Rosbag1Damage, HostileChunkSizeIsAnErrorNotAnAllocation) {
  const std::string path = name("hostile_src");
  write_small_bag(path, GetParam());
  auto bytes = test::read_bytes(path);
  const size_t at = find_bytes(bytes, std::string("size="), 4117);
  ASSERT_NE(at, std::string::npos);
  const uint32_t huge = 0xfffffff0u;
  std::memcpy(bytes.data() + at + 5, &huge, 4);
  const std::string bad_path = name("hostile");
  test::write_bytes(bad_path, bytes, bytes.size());
  auto reader = open_rosbag1(bad_path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();  // the index is intact
  auto messages = test::read_all(**reader);
  ASSERT_FALSE(messages.ok());
  EXPECT_NE(messages.error().message.find("chunk at offset 4117"), std::string::npos) << messages.error().message;
}

TEST_P(Rosbag1Damage, HostileIndexCountsFallBackToScanning) {
  const std::string path = name("counts_src");
  const auto bodies = write_small_bag(path, GetParam());
  auto bytes = test::read_bytes(path);
  const size_t at = find_bytes(bytes, "chunk_count=");
  const uint32_t huge = 0xffffffffu;
  std::memcpy(bytes.data() + at + 12, &huge, 4);
  const std::string bad_path = name("counts");
  test::write_bytes(bad_path, bytes, bytes.size());
  auto reader = open_rosbag1(bad_path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  ASSERT_FALSE((*reader)->warnings().empty());
  const Outcome outcome = open_and_read(bad_path, &bodies);
  EXPECT_TRUE(outcome.read_ok) << outcome.error;
  EXPECT_EQ(outcome.delivered, bodies.size());
}

INSTANTIATE_TEST_SUITE_P(AllCompressions, Rosbag1Damage,
                         ::testing::Values(Compression::kNone, Compression::kBz2, Compression::kLz4),
                         [](const ::testing::TestParamInfo<Compression>& p) { return std::string(test::compression_arg(p.param)); });

}  // namespace
}  // namespace slict::io
