// slict_data info / dump, run in-process on a bag written with create_rosbag1 and on a synthetic KITTI
// folder, and the executable itself for exit statuses.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "data_commands.hpp"
#include "kitti_fixture.hpp"
#include "slict/io/bag_formats.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace slict::data {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int status = 0;
  std::string out, err;
};

CliRun run(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  CliRun r;
  r.status = run_slict_data(args, out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

size_t lines(const std::string& s) {
  size_t n = 0;
  for (char c : s) n += c == '\n' ? 1 : 0;
  return n;
}

/// 3 clouds (4 points, Velodyne layout), 5 IMU messages, 2 messages of another type.
std::string write_bag() {
  const std::string path = (fs::path(SLICT_TEST_TMP_DIR) / "slict_data_cli.bag").string();
  auto w = io::create_rosbag1(path, io::Compression::kLz4);
  EXPECT_TRUE(w.ok());
  const int pc = *(*w)->add_topic("/velodyne_points", msgs::kPointCloud2Ros1, io::pointcloud2_definition_ros1());
  const int imu = *(*w)->add_topic("/imu/data", msgs::kImuRos1, io::imu_definition_ros1());
  const int other = *(*w)->add_topic("/gps/fix_raw", "std_msgs/String", "string data\n");
  const Time t0 = Time::from_sec_nsec(1600000000, 0);
  msgs::CloudLayout layout;
  layout.time = msgs::CloudTimeConvention::kVelodyneTime;
  for (int k = 0; k < 3; ++k) {
    PointCloud c;
    c.stamp = t0 + Duration::milliseconds(100 * k);
    c.frame_id = "velodyne";
    for (int i = 0; i < 4; ++i) {
      Point p;
      p.x = 1.5f + static_cast<float>(i);
      p.ring = static_cast<uint16_t>(i);
      p.intensity = 7.0f;
      p.dt_ns = 25000000 * i;
      c.points.push_back(p);
    }
    EXPECT_TRUE((*w)->write(pc, c.stamp + Duration::milliseconds(110), io::encode_pointcloud2(*msgs::make_pointcloud2(c, layout), io::Encoding::kRos1)).ok());
  }
  for (int i = 0; i < 5; ++i) {
    ImuSample s;
    s.stamp = t0 + Duration::milliseconds(50 * i);
    s.accel = Eigen::Vector3d(0.25, 0, 9.75);
    s.gyro = Eigen::Vector3d(0, 0, 0.5);
    EXPECT_TRUE((*w)->write(imu, s.stamp, io::encode_imu(msgs::make_imu_msg(s, "imu_link"), io::Encoding::kRos1)).ok());
  }
  const std::vector<uint8_t> text = {3, 0, 0, 0, 'a', 'b', 'c'};
  EXPECT_TRUE((*w)->write(other, t0, text).ok());
  EXPECT_TRUE((*w)->write(other, t0 + Duration::milliseconds(1), text).ok());
  EXPECT_TRUE((*w)->close().ok());
  return path;
}

TEST(SlictData, InfoOnABag) {
  const std::string bag = write_bag();
  const CliRun j = run({"info", bag, "--json"});
  ASSERT_EQ(j.status, 0) << j.err;
  EXPECT_EQ(lines(j.out), 1u);
  EXPECT_TRUE(has(j.out, "\"message_count\":10,")) << j.out;
  EXPECT_TRUE(has(j.out, "{\"name\":\"/velodyne_points\",\"type\":\"sensor_msgs/PointCloud2\",\"kind\":\"pointcloud2\","
                         "\"encoding\":\"ros1\",\"message_count\":3}")) << j.out;
  EXPECT_TRUE(has(j.out, "\"name\":\"/imu/data\",\"type\":\"sensor_msgs/Imu\",\"kind\":\"imu\",\"encoding\":\"ros1\","
                         "\"message_count\":5}")) << j.out;
  EXPECT_TRUE(has(j.out, "\"kind\":\"other\",\"encoding\":\"ros1\",\"message_count\":2}")) << j.out;
  EXPECT_TRUE(has(j.out, "\"start\":\"1600000000.000000000\"")) << j.out;
  EXPECT_TRUE(has(j.out, "\"end\":\"1600000000.310000000\"")) << j.out;  // the last cloud's record time
  EXPECT_TRUE(has(j.out, "\"duration_s\":0.31")) << j.out;
  const CliRun t = run({"info", bag});
  ASSERT_EQ(t.status, 0);
  EXPECT_TRUE(has(t.out, "messages:  10")) << t.out;
  EXPECT_TRUE(has(t.out, "/velodyne_points        3 msgs  sensor_msgs/PointCloud2")) << t.out;
}

TEST(SlictData, DumpDecodesCloudsAndImu) {
  const std::string bag = write_bag();
  const CliRun c = run({"dump", bag, "--topic", "/velodyne_points", "--points", "2"});
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_EQ(lines(c.out), 3u);
  EXPECT_TRUE(has(c.out, "\"header\":{\"seq\":0,\"stamp\":\"1600000000.100000000\"")) << c.out;
  EXPECT_TRUE(has(c.out, "\"height\":1,\"width\":4,\"fields\":[{\"name\":\"x\",\"offset\":0,\"datatype\":\"float32\",\"count\":1}"))
      << c.out;
  EXPECT_TRUE(has(c.out, "\"time_field\":\"time\",\"time_convention\":\"float32 s relative\"")) << c.out;
  // Numbers as nlohmann-json writes them: a double with an integral value keeps its ".0".
  EXPECT_TRUE(has(c.out, "\"points\":[{\"x\":1.5,\"y\":0.0,\"z\":0.0,\"intensity\":7.0,\"ring\":0,\"dt_ns\":0},"
                         "{\"x\":2.5,\"y\":0.0,\"z\":0.0,\"intensity\":7.0,\"ring\":1,\"dt_ns\":25000000}]")) << c.out;
  const CliRun raw = run({"dump", bag, "--topic", "/velodyne_points", "--limit", "1", "--points", "1", "--raw"});
  ASSERT_EQ(raw.status, 0);
  EXPECT_EQ(lines(raw.out), 1u);
  EXPECT_TRUE(has(raw.out, "\"points\":[{\"x\":1.5,\"y\":0.0,\"z\":0.0,\"intensity\":7.0,\"ring\":0.0,\"time\":0.0}]")) << raw.out;
  const CliRun imu = run({"dump", bag, "--topic", "/imu/data", "--limit", "2"});
  ASSERT_EQ(imu.status, 0);
  EXPECT_EQ(lines(imu.out), 2u);
  EXPECT_TRUE(has(imu.out, "\"frame_id\":\"imu_link\"},\"orientation\":[0.0,0.0,0.0,1.0],"
                           "\"orientation_covariance\":[-1.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0],\"angular_velocity\":[0.0,0.0,0.5]")) << imu.out;
  EXPECT_TRUE(has(imu.out, "\"linear_acceleration\":[0.25,0.0,9.75]")) << imu.out;
  const CliRun other = run({"dump", bag, "--topic", "/gps/fix_raw"});
  EXPECT_TRUE(has(other.out, "\"type\":\"std_msgs/String\",\"bytes\":7")) << other.out;
  const CliRun missing = run({"dump", bag, "--topic", "/nope"});
  EXPECT_EQ(missing.status, 1);
  EXPECT_TRUE(has(missing.err, "topic /nope is not in the bag; topics: ")) << missing.err;
}

TEST(SlictData, KittiInfoAndDump) {
  const io::testing::KittiFixture f = io::testing::KittiFixture::write("slict_data_kitti");
  const CliRun j = run({"info", f.root.string(), "--json"});
  ASSERT_EQ(j.status, 0) << j.err;
  EXPECT_TRUE(has(j.out, "\"format\":\"kitti raw\"")) << j.out;
  EXPECT_TRUE(has(j.out, "\"scans\":3,\"oxts_records\":3,\"points\":{\"total\":66,\"min\":20,\"max\":24}")) << j.out;
  EXPECT_TRUE(has(j.out, "\"R\":[0.0,-1.0,0.0,1.0,0.0,0.0,0.0,0.0,1.0],\"T\":[0.5,-0.25,1.0]")) << j.out;
  EXPECT_TRUE(has(j.out, "\"start\":\"1317042272.349659964\"")) << j.out;
  const CliRun scans = run({"dump", f.drive.string(), "--topic", "velodyne_points"});
  ASSERT_EQ(scans.status, 0) << scans.err;
  EXPECT_EQ(lines(scans.out), 3u);
  EXPECT_TRUE(has(scans.out, "\"points_in_file\":22")) << scans.out;
  EXPECT_TRUE(has(scans.out, "\"rings\":2")) << scans.out;
  const CliRun oxts = run({"dump", f.date.string(), "--topic", "oxts", "--limit", "1"});
  ASSERT_EQ(oxts.status, 0);
  EXPECT_EQ(lines(oxts.out), 1u);
  EXPECT_TRUE(has(oxts.out, "\"lat\":0.125,\"lon\":1.125")) << oxts.out;
  EXPECT_TRUE(has(oxts.out, "\"imu\":{\"accel\":[11.125,12.125,13.125],\"gyro\":[17.125,18.125,19.125]}")) << oxts.out;
}

TEST(SlictData, UsageAndErrors) {
  EXPECT_EQ(run({}).status, 2);
  EXPECT_EQ(run({"frobnicate"}).status, 2);
  const CliRun help = run({"info", "--help"});
  EXPECT_EQ(help.status, 0);
  EXPECT_TRUE(has(help.out, "Usage: slict_data info [OPTIONS] DATASET")) << help.out;
  const CliRun no_topic = run({"dump", "x.bag"});
  EXPECT_EQ(no_topic.status, 2);
  EXPECT_TRUE(has(no_topic.err, "--topic is required")) << no_topic.err;
  EXPECT_EQ(run({"dump", "x.bag", "--topic", "/a", "--limit", "ten"}).status, 2);
  EXPECT_EQ(run({"info", "a", "b"}).status, 2);
  EXPECT_EQ(run({"info", "--bogus", "a"}).status, 2);
  const CliRun missing = run({"info", (fs::path(SLICT_TEST_TMP_DIR) / "no_such_file.bag").string()});
  EXPECT_EQ(missing.status, 1);
  EXPECT_TRUE(has(missing.err, "slict_data info: error: ")) << missing.err;
}

TEST(SlictData, ExecutableExitStatus) {
  auto status_of = [](const std::string& cmd) {
    const int s = std::system((cmd + " > /dev/null 2>&1").c_str());
    return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  };
  const std::string exe = SLICT_DATA_TOOL;
  EXPECT_EQ(status_of(exe + " --help"), 0);
  EXPECT_EQ(status_of(exe + " info"), 2);
  EXPECT_EQ(status_of(exe + " info " + std::string(SLICT_TEST_TMP_DIR) + "/no_such_file.bag"), 1);
  EXPECT_EQ(status_of(exe + " info " + write_bag() + " --json"), 0);
}

}  // namespace
}  // namespace slict::data
