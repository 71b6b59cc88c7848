#pragma once
// Helpers of the ROS 2 bag tests: scratch folders, files as bytes, the fixture bag written by slict and
// the check that a reader delivers exactly the fixture messages.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fixture_values.hpp"
#include "slict/io/bag_formats.hpp"
#include "slict/io/message_reader.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::io::test {

/// The running test's own folder under the test build's tmp dir (ctest runs tests in parallel).
inline std::filesystem::path test_root() {
  const testing::TestInfo* info = testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "." + info->name();
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  return std::filesystem::path(SLICT_TEST_TMP_DIR) / "io_ros2" / name;
}

/// A fresh, empty folder of the running test.
inline std::string scratch_dir(const std::string& name) {
  const std::filesystem::path dir = test_root() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

inline std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline void write_bytes(const std::string& path, std::span<const uint8_t> bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

/// The CDR body of fixture message `m`, from slict's encoder.
inline std::vector<uint8_t> fixture_body(const FixtureMessage& m) {
  return m.topic == "/imu" ? encode_imu(imu_message(m.index), Encoding::kCdr)
                           : encode_pointcloud2(cloud_message(m.index), Encoding::kCdr);
}

/// Writes the fixture bag with slict's MCAP writer; `order` lists the messages in writing order.
inline Status write_fixture_mcap(const std::string& path, Compression compression, size_t chunk_size,
                                 const std::vector<FixtureMessage>& order) {
  SLICT_ASSIGN_OR_RETURN(auto writer, create_mcap(path, compression, chunk_size));
  SLICT_ASSIGN_OR_RETURN(int imu, writer->add_topic("/imu", msgs::kImuRos2, imu_definition_ros2()));
  SLICT_ASSIGN_OR_RETURN(int points, writer->add_topic("/points", msgs::kPointCloud2Ros2, pointcloud2_definition_ros2()));
  for (const FixtureMessage& m : order) {
    SLICT_RETURN_IF_ERROR(writer->write(m.topic == "/imu" ? imu : points, m.log_time, fixture_body(m)));
  }
  return writer->close();
}

inline const TopicInfo* find_topic(const MessageReader& reader, const std::string& name) {
  for (const TopicInfo& t : reader.topics()) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

/// True when `reader` holds exactly the fixture topics and delivers every fixture message, in log-time
/// order, with the fixture values.
inline testing::AssertionResult holds_fixture(MessageReader& reader, const std::vector<std::string>& only = {}) {
  const TopicInfo* imu = find_topic(reader, "/imu");
  const TopicInfo* points = find_topic(reader, "/points");
  if (reader.topics().size() != 2 || imu == nullptr || points == nullptr) {
    return testing::AssertionFailure() << "topics: " << reader.topics().size();
  }
  if (imu->type != msgs::kImuRos2 || points->type != msgs::kPointCloud2Ros2 || imu->encoding != Encoding::kCdr ||
      points->encoding != Encoding::kCdr) {
    return testing::AssertionFailure() << "types " << imu->type << ", " << points->type;
  }
  if (imu->message_count != kImuCount || points->message_count != kCloudCount) {
    return testing::AssertionFailure() << "counts " << imu->message_count << ", " << points->message_count;
  }
  if (reader.start_time() != imu_log_time(0) || reader.end_time() != imu_log_time(kImuCount - 1)) {
    return testing::AssertionFailure() << "time range " << reader.start_time().to_string() << " .. "
                                       << reader.end_time().to_string();
  }
  std::vector<FixtureMessage> expected;
  for (const FixtureMessage& m : all_messages()) {
    if (only.empty() || std::find(only.begin(), only.end(), m.topic) != only.end()) expected.push_back(m);
  }
  size_t n = 0;
  std::string failure;
  const Status status = reader.read(only, [&](const Message& msg) -> Status {
    if (n >= expected.size()) return make_error(ErrorCode::kFailed, "more messages than written");
    const FixtureMessage& want = expected[n++];
    const std::string where = "message " + std::to_string(n - 1);
    if (msg.topic == nullptr || msg.topic->name != want.topic) return make_error(ErrorCode::kFailed, where + ": topic");
    if (msg.log_time != want.log_time) {
      return make_error(ErrorCode::kFailed, where + ": log time " + msg.log_time.to_string() + " instead of " +
                                                want.log_time.to_string());
    }
    if (want.topic == "/imu") {
      SLICT_ASSIGN_OR_RETURN(msgs::ImuMsg imu_msg, decode_imu(msg.data, Encoding::kCdr));
      if (!same_imu(imu_msg, imu_message(want.index))) return make_error(ErrorCode::kFailed, where + ": imu values");
    } else {
      SLICT_ASSIGN_OR_RETURN(msgs::PointCloud2Msg cloud, decode_pointcloud2(msg.data, Encoding::kCdr));
      if (!same_cloud(cloud, cloud_message(want.index))) return make_error(ErrorCode::kFailed, where + ": cloud values");
    }
    return ok_status();
  });
  if (!status.ok()) return testing::AssertionFailure() << status.error().to_string();
  if (n != expected.size()) return testing::AssertionFailure() << n << " messages instead of " << expected.size();
  return testing::AssertionSuccess();
}

}  // namespace slict::io::test
