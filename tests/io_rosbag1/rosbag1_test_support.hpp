#pragma once
// Helpers of the ROS 1 bag tests: temp paths, file bytes, the python3-rosbag fixture script, and
// writing/reading/checking the fixture bag (fixture_values.hpp).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "fixture_values.hpp"
#include "slict/io/bag_formats.hpp"
#include "slict/io/message_reader.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::io::test {

inline std::string tmp_path(const std::string& name) { return std::string(SLICT_TEST_TMP_DIR) + "/rosbag1_" + name; }

inline std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes, size_t n) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(n));
}

inline const char* compression_arg(Compression c) {
  return c == Compression::kBz2 ? "bz2" : c == Compression::kLz4 ? "lz4" : "none";
}

inline std::string fixture_script() { return std::string(SLICT_SOURCE_DIR) + "/tests/io_rosbag1/rosbag_fixture.py"; }

/// True when Debian's python3-rosbag and python3-sensor-msgs import under /usr/bin/python3.
inline bool python_rosbag_available() {
  static const bool available =
      std::system("/usr/bin/python3 -c 'import rosbag, sensor_msgs.msg' >/dev/null 2>&1") == 0;
  return available;
}

/// Runs the fixture script with `args`; returns its exit status (output goes to the test log).
inline int run_fixture(const std::string& args) {
  const std::string command = "/usr/bin/python3 " + fixture_script() + " " + args;
  const int rc = std::system(command.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/// Writes the fixture as rosbag_fixture.py does: all IMU messages, then all clouds.
inline void write_fixture_bag(const std::string& path, Compression compression, size_t chunk_size = 8192) {
  auto writer = create_rosbag1(path, compression, chunk_size);
  ASSERT_TRUE(writer.ok()) << writer.error().to_string();
  auto imu = (*writer)->add_topic("/imu", msgs::kImuRos1, imu_definition_ros1());
  auto points = (*writer)->add_topic("/points", msgs::kPointCloud2Ros1, pointcloud2_definition_ros1());
  ASSERT_TRUE(imu.ok() && points.ok());
  for (int i = 0; i < fixture::kNumImu; ++i) {
    const auto body = encode_imu(fixture::make_imu(i), Encoding::kRos1);
    ASSERT_TRUE((*writer)->write(*imu, fixture::imu_log_time(i), body).ok());
  }
  for (int j = 0; j < fixture::kNumCloud; ++j) {
    const auto body = encode_pointcloud2(fixture::make_cloud(j), Encoding::kRos1);
    ASSERT_TRUE((*writer)->write(*points, fixture::cloud_log_time(j), body).ok());
  }
  const Status closed = (*writer)->close();
  ASSERT_TRUE(closed.ok()) << closed.error().to_string();
}

struct ReadMessage {
  std::string topic;
  Time log_time;
  std::vector<uint8_t> data;
};

inline Result<std::vector<ReadMessage>> read_all(MessageReader& reader, const std::vector<std::string>& topics = {}) {
  std::vector<ReadMessage> out;
  Status status = reader.read(topics, [&](const Message& m) {
    out.push_back(ReadMessage{m.topic->name, m.log_time, std::vector<uint8_t>(m.data.begin(), m.data.end())});
    return ok_status();
  });
  if (!status.ok()) return status.error();
  return out;
}

inline const TopicInfo* find_topic(const MessageReader& reader, const std::string& name) {
  for (const TopicInfo& t : reader.topics()) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

inline void expect_imu_equal(const msgs::ImuMsg& a, const msgs::ImuMsg& b) {
  EXPECT_EQ(a.header.seq, b.header.seq);
  EXPECT_EQ(a.header.stamp, b.header.stamp);
  EXPECT_EQ(a.header.frame_id, b.header.frame_id);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(a.orientation[k], b.orientation[k]);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(a.angular_velocity[k], b.angular_velocity[k]);
    EXPECT_EQ(a.linear_acceleration[k], b.linear_acceleration[k]);
  }
  for (int k = 0; k < 9; ++k) {
    EXPECT_EQ(a.orientation_covariance[k], b.orientation_covariance[k]);
    EXPECT_EQ(a.angular_velocity_covariance[k], b.angular_velocity_covariance[k]);
    EXPECT_EQ(a.linear_acceleration_covariance[k], b.linear_acceleration_covariance[k]);
  }
}

inline void expect_cloud_equal(const msgs::PointCloud2Msg& a, const msgs::PointCloud2Msg& b) {
  EXPECT_EQ(a.header.seq, b.header.seq);
  EXPECT_EQ(a.header.stamp, b.header.stamp);
  EXPECT_EQ(a.header.frame_id, b.header.frame_id);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.width, b.width);
  ASSERT_EQ(a.fields.size(), b.fields.size());
  for (size_t k = 0; k < a.fields.size(); ++k) {
    EXPECT_EQ(a.fields[k].name, b.fields[k].name);
    EXPECT_EQ(a.fields[k].offset, b.fields[k].offset);
    EXPECT_EQ(a.fields[k].datatype, b.fields[k].datatype);
    EXPECT_EQ(a.fields[k].count, b.fields[k].count);
  }
  EXPECT_EQ(a.is_bigendian, b.is_bigendian);
  EXPECT_EQ(a.point_step, b.point_step);
  EXPECT_EQ(a.row_step, b.row_step);
  EXPECT_EQ(a.data, b.data);
  EXPECT_EQ(a.is_dense, b.is_dense);
}

/// Checks a reader over the fixture bag: topics, counts, times, order, decoded values, and that
/// re-encoding each decoded body gives the stored bytes back.
inline void expect_fixture_bag(MessageReader& reader) {
  ASSERT_EQ(reader.topics().size(), 2u);
  const TopicInfo* imu = find_topic(reader, "/imu");
  const TopicInfo* points = find_topic(reader, "/points");
  ASSERT_NE(imu, nullptr);
  ASSERT_NE(points, nullptr);
  EXPECT_EQ(imu->type, msgs::kImuRos1);
  EXPECT_EQ(points->type, msgs::kPointCloud2Ros1);
  EXPECT_EQ(imu->definition, imu_definition_ros1());
  EXPECT_EQ(points->definition, pointcloud2_definition_ros1());
  EXPECT_EQ(imu->encoding, Encoding::kRos1);
  EXPECT_EQ(imu->message_count, static_cast<uint64_t>(fixture::kNumImu));
  EXPECT_EQ(points->message_count, static_cast<uint64_t>(fixture::kNumCloud));
  EXPECT_EQ(reader.start_time(), fixture::imu_log_time(0));
  EXPECT_EQ(reader.end_time(), std::max(fixture::imu_log_time(fixture::kNumImu - 1),
                                        fixture::cloud_log_time(fixture::kNumCloud - 1)));

  auto messages = read_all(reader);
  ASSERT_TRUE(messages.ok()) << messages.error().to_string();
  ASSERT_EQ(messages->size(), static_cast<size_t>(fixture::kNumImu + fixture::kNumCloud));
  int next_imu = 0;
  int next_cloud = 0;
  for (size_t k = 0; k < messages->size(); ++k) {
    const ReadMessage& m = (*messages)[k];
    if (k > 0) {
      ASSERT_LE((*messages)[k - 1].log_time, m.log_time) << "message " << k << " out of order";
    }
    if (m.topic == "/imu") {
      ASSERT_LT(next_imu, fixture::kNumImu);
      EXPECT_EQ(m.log_time, fixture::imu_log_time(next_imu));
      auto decoded = decode_imu(m.data, Encoding::kRos1);
      ASSERT_TRUE(decoded.ok()) << decoded.error().to_string();
      expect_imu_equal(*decoded, fixture::make_imu(next_imu));
      EXPECT_EQ(encode_imu(*decoded, Encoding::kRos1), m.data);
      ++next_imu;
    } else {
      ASSERT_EQ(m.topic, "/points");
      ASSERT_LT(next_cloud, fixture::kNumCloud);
      EXPECT_EQ(m.log_time, fixture::cloud_log_time(next_cloud));
      auto decoded = decode_pointcloud2(m.data, Encoding::kRos1);
      ASSERT_TRUE(decoded.ok()) << decoded.error().to_string();
      expect_cloud_equal(*decoded, fixture::make_cloud(next_cloud));
      EXPECT_EQ(encode_pointcloud2(*decoded, Encoding::kRos1), m.data);
      ++next_cloud;
    }
  }
  EXPECT_EQ(next_imu, fixture::kNumImu);
  EXPECT_EQ(next_cloud, fixture::kNumCloud);
}

}  // namespace slict::io::test
