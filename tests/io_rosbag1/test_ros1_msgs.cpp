// ROS 1 serialisation of PointCloud2 and Imu: round trips, the exact layout, and every short or
// hostile body rejected with an error.
#include <gtest/gtest.h>

#include "fixture_values.hpp"
#include "rosbag1_test_support.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::io {
namespace {

TEST(Ros1Msgs, ImuRoundTripAndSize) {
  const msgs::ImuMsg msg = fixture::make_imu(7);
  const auto bytes = encode_imu(msg, Encoding::kRos1);
  // seq, sec, nsec, frame_id length + "imu_link", then 4 + 9 + 3 + 9 + 3 + 9 float64.
  EXPECT_EQ(bytes.size(), 16u + 8u + 37u * 8u);
  auto decoded = decode_imu(bytes, Encoding::kRos1);
  ASSERT_TRUE(decoded.ok()) << decoded.error().to_string();
  test::expect_imu_equal(*decoded, msg);
}

TEST(Ros1Msgs, PointCloud2RoundTripAndLayout) {
  const msgs::PointCloud2Msg msg = fixture::make_cloud(3);
  const auto bytes = encode_pointcloud2(msg, Encoding::kRos1);
  size_t fields = 0;
  for (const msgs::PointFieldMsg& f : msg.fields) fields += 13 + f.name.size();
  EXPECT_EQ(bytes.size(), 16u + 8u + 8u + 4u + fields + 1u + 8u + 4u + msg.data.size() + 1u);
  // The stamp sits after seq as (uint32 sec, uint32 nsec).
  uint32_t sec = 0;
  uint32_t nsec = 0;
  std::memcpy(&sec, bytes.data() + 4, 4);
  std::memcpy(&nsec, bytes.data() + 8, 4);
  EXPECT_EQ(Time::from_sec_nsec(sec, nsec), msg.header.stamp);
  auto decoded = decode_pointcloud2(bytes, Encoding::kRos1);
  ASSERT_TRUE(decoded.ok()) << decoded.error().to_string();
  test::expect_cloud_equal(*decoded, msg);
}

TEST(Ros1Msgs, EveryShortBodyIsAnError) {
  const auto imu = encode_imu(fixture::make_imu(1), Encoding::kRos1);
  for (size_t n = 0; n < imu.size(); ++n) {
    auto r = decode_imu(std::span(imu.data(), n), Encoding::kRos1);
    ASSERT_FALSE(r.ok()) << "imu cut at " << n;
    EXPECT_EQ(r.error().code, ErrorCode::kTruncated);
    EXPECT_NE(r.error().message.find("offset"), std::string::npos) << r.error().message;
  }
  const auto cloud = encode_pointcloud2(fixture::make_cloud(0), Encoding::kRos1);
  for (size_t n = 0; n < cloud.size(); ++n) {
    auto r = decode_pointcloud2(std::span(cloud.data(), n), Encoding::kRos1);
    ASSERT_FALSE(r.ok()) << "cloud cut at " << n;
  }
}

TEST(Ros1Msgs, TrailingBytesAreAnError) {
  auto imu = encode_imu(fixture::make_imu(1), Encoding::kRos1);
  imu.push_back(0);
  auto r = decode_imu(imu, Encoding::kRos1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kCorrupt);
}

TEST(Ros1Msgs, HostileLengthsAreRejectedWithoutAllocating) {
  msgs::PointCloud2Msg msg = fixture::make_cloud(0);
  auto bytes = encode_pointcloud2(msg, Encoding::kRos1);
  // The fields count sits after header (16 + 8 bytes of "velodyne") and height, width.
  const size_t fields_at = 16 + msg.header.frame_id.size() + 8;
  const uint32_t huge = 0xffffffffu;
  auto hostile = bytes;
  std::memcpy(hostile.data() + fields_at, &huge, 4);
  auto r = decode_pointcloud2(hostile, Encoding::kRos1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kCorrupt);
  // frame_id length of 4 GiB.
  hostile = bytes;
  std::memcpy(hostile.data() + 12, &huge, 4);
  r = decode_pointcloud2(hostile, Encoding::kRos1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kTruncated);
}

TEST(Ros1Msgs, TypeNamesAndDefinitions) {
  EXPECT_TRUE(msgs::is_pointcloud2_type("sensor_msgs/PointCloud2"));
  EXPECT_TRUE(msgs::is_pointcloud2_type("sensor_msgs/msg/PointCloud2"));
  EXPECT_FALSE(msgs::is_pointcloud2_type("sensor_msgs/PointCloud"));
  EXPECT_TRUE(msgs::is_imu_type("sensor_msgs/Imu"));
  EXPECT_TRUE(msgs::is_imu_type("sensor_msgs/msg/Imu"));
  EXPECT_FALSE(msgs::is_imu_type("sensor_msgs/msg/ImuX"));
  // ROS 1 full texts carry their dependencies after 80 '=' as gendeps writes them.
  const std::string rule = std::string(80, '=') + "\nMSG: ";
  EXPECT_NE(pointcloud2_definition_ros1().find(rule + "std_msgs/Header\n"), std::string::npos);
  EXPECT_NE(pointcloud2_definition_ros1().find(rule + "sensor_msgs/PointField\n"), std::string::npos);
  EXPECT_NE(imu_definition_ros1().find(rule + "geometry_msgs/Quaternion\n"), std::string::npos);
  EXPECT_NE(imu_definition_ros1().find(rule + "geometry_msgs/Vector3\n"), std::string::npos);
  EXPECT_EQ(pointcloud2_definition_ros1().find("builtin_interfaces"), std::string::npos);
  // ros2msg: the top-level text first, the ROS 2 header with builtin_interfaces/Time.
  EXPECT_EQ(pointcloud2_definition_ros2().rfind("# This message holds a collection", 0), 0u);
  EXPECT_NE(pointcloud2_definition_ros2().find(rule + "builtin_interfaces/Time\n"), std::string::npos);
  EXPECT_NE(imu_definition_ros2().find(rule + "std_msgs/Header\n"), std::string::npos);
  EXPECT_NE(imu_definition_ros2().find("\nstd_msgs/Header header\n"), std::string::npos);
}

}  // namespace
}  // namespace slict::io
