// End to end: every scenario in both formats, read back by slict's open_bag and decode_cloud with the
// calibration file, the ground truth file and the scenario file the run wrote; ROS 1 bags also by
// Debian's python3-rosbag. Points decoded that way still lie on the true surfaces.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <tbb/global_control.h>

#include "sim_test_util.hpp"
#include "slict/interfaces/lie.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/interfaces/trajectory_io.hpp"
#include "slict/io/message_reader.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/msgs/cloud_decode.hpp"
#include "slict/sim/sequence.hpp"

namespace slict::sim {
namespace {

namespace fs = std::filesystem;
using testing::short_scenario;

struct Written {
  SequenceOutput out;
  SequenceStats stats;
  ScenarioOptions scenario;
};

/// A short, moving version of a scenario with two lidars (the second on its own clock).
ScenarioOptions test_scenario(const std::string& name) {
  ScenarioOptions s = short_scenario(name, 1.2, false);
  s.trajectory.still_time = Duration::seconds(0.2);
  s.sensors.lidars[0].columns = 512;
  SimLidarOptions second = vertical_lidar(s.sensors.lidars[0]);
  second.time_offset = Duration::milliseconds(10);
  s.sensors.lidars.push_back(second);
  s.sensors.imu.time_offset = Duration::milliseconds(-3);
  return s;
}

Written write(const ScenarioOptions& s, BagFormat format, const std::string& tag) {
  Written w;
  w.scenario = s;
  const std::string stem = std::string(SLICT_TEST_TMP_DIR) + "/sim_" + tag;
  w.out.bag_path = stem + (format == BagFormat::kMcap ? ".mcap" : ".bag");
  w.out.format = format;
  w.out.ground_truth_path = stem + ".gt.tum";
  w.out.calibration_path = stem + ".calib.yaml";
  w.out.scenario_path = stem + ".scenario.yaml";
  auto sim = Simulation::create(s);
  EXPECT_TRUE(sim.ok());
  if (!sim.ok()) return w;
  auto stats = write_sequence(**sim, w.out);
  EXPECT_TRUE(stats.ok()) << (stats.ok() ? "" : stats.error().to_string());
  if (stats.ok()) w.stats = *stats;
  return w;
}

Pose interpolate(const std::vector<StampedPose>& gt, Time t) {
  auto it = std::lower_bound(gt.begin(), gt.end(), t, [](const StampedPose& p, Time x) { return p.stamp < x; });
  if (it == gt.begin()) return gt.front().pose;
  if (it == gt.end()) return gt.back().pose;
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  return lie::interpolate(a.pose, b.pose, (t - a.stamp).seconds() / (b.stamp - a.stamp).seconds());
}

/// Reads everything back as a user would and checks it against the simulation.
void check_readback(const Written& w) {
  SensorOptions calib;
  const Status cs = load_options_from_file(w.out.calibration_path, calib);
  ASSERT_TRUE(cs.ok()) << cs.error().to_string();
  ASSERT_EQ(calib.lidars.size(), 2U);
  ScenarioOptions again;
  ASSERT_TRUE(load_options_from_file(w.out.scenario_path, again).ok());
  auto sim = Simulation::create(again);  // the world rebuilt from the file alone
  ASSERT_TRUE(sim.ok());
  auto gt = read_trajectory(w.out.ground_truth_path, TrajectoryFormat::kTum);
  ASSERT_TRUE(gt.ok());
  ASSERT_EQ(gt->size(), w.stats.imu_samples);
  const auto imu = (*sim)->imu();

  auto reader = io::open_bag(w.out.bag_path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  std::map<std::string, uint64_t> counts;
  for (const auto& t : (*reader)->topics()) counts[t.name] = t.message_count;
  EXPECT_EQ(counts["/lidar0/points"], w.stats.sweeps[0]);
  EXPECT_EQ(counts["/lidar1/points"], w.stats.sweeps[1]);
  EXPECT_EQ(counts["/imu/data"], w.stats.imu_samples);

  const double sigma = w.scenario.sensors.lidars[0].range_noise;
  size_t checked = 0, far = 0, imu_seen = 0, kept = 0, in = 0;
  double worst = 0;
  const Status rs = (*reader)->read({}, [&](const io::Message& m) -> Status {
    if (msgs::is_imu_type(m.topic->type)) {
      SLICT_ASSIGN_OR_RETURN(const msgs::ImuMsg msg, io::decode_imu(m.data, m.topic->encoding));
      SLICT_ASSIGN_OR_RETURN(const ImuSample s, msgs::decode_imu_sample(msg, calib.imu));
      const ImuRecord& r = imu[imu_seen++];
      EXPECT_EQ(s.stamp, r.t_true);
      EXPECT_EQ(s.gyro, r.measured.gyro);
      EXPECT_EQ(s.accel, r.measured.accel);
      return ok_status();
    }
    const size_t id = m.topic->name == "/lidar0/points" ? 0 : 1;
    SLICT_ASSIGN_OR_RETURN(const msgs::PointCloud2Msg msg, io::decode_pointcloud2(m.data, m.topic->encoding));
    SLICT_ASSIGN_OR_RETURN(const msgs::DecodedCloud cloud, msgs::decode_cloud(msg, calib.lidars[id], static_cast<uint8_t>(id)));
    in += cloud.stats.input_points;
    kept += cloud.stats.kept;
    for (size_t i = 0; i < cloud.cloud.size(); i += 5) {
      // decode_cloud puts the stamp in the body clock: the pose at the point's own time, then the extrinsic.
      const Pose T_world_lidar = interpolate(*gt, cloud.cloud.point_time(i)) * calib.lidars[id].T_body_lidar;
      const double d = (*sim)->world().distance(T_world_lidar * cloud.cloud.points[i].xyz_d(), 1.0);
      worst = std::max(worst, d);
      far += d > 3.0 * sigma ? 1 : 0;
      ++checked;
    }
    return ok_status();
  });
  ASSERT_TRUE(rs.ok()) << rs.error().to_string();
  EXPECT_EQ(imu_seen, imu.size());
  EXPECT_GE(static_cast<double>(kept), 0.999 * static_cast<double>(in));  // the sim already applied the ranges
  EXPECT_GT(checked, 5000U);
  EXPECT_LT(worst, 6.0 * sigma + 1e-3);  // + interpolation of the 200 Hz ground truth
  EXPECT_LT(static_cast<double>(far), 0.005 * static_cast<double>(checked));
}

TEST(SimSequence, EveryScenarioInBothFormatsReadsBackOntoTheTrueSurfaces) {
  for (const std::string& name : scenario_names()) {
    for (const BagFormat format : {BagFormat::kRosbag1, BagFormat::kMcap}) {
      SCOPED_TRACE(name + (format == BagFormat::kMcap ? " mcap" : " bag"));
      const Written w = write(test_scenario(name), format, name);
      check_readback(w);
      auto reader = io::open_bag(w.out.bag_path);
      ASSERT_TRUE(reader.ok());
      EXPECT_NE((*reader)->format_name().find(format == BagFormat::kMcap ? "mcap" : "ros1"), std::string::npos);
    }
  }
}

TEST(SimSequence, EveryPointLayoutDecodesOntoTheTrueSurfaces) {
  struct Case {
    PointLayout layout;
    StampPosition stamp;
    const char* tag;
  };
  for (const Case& c : {Case{PointLayout::kVelodyne, StampPosition::kEnd, "velodyne_end"},
                        Case{PointLayout::kLivox, StampPosition::kStart, "livox"},
                        Case{PointLayout::kOuster, StampPosition::kEnd, "ouster_end"},  // NTU VIRAL's convention
                        Case{PointLayout::kHesai, StampPosition::kEnd, "hesai_end"},
                        Case{PointLayout::kNoTime, StampPosition::kStart, "no_time"}}) {
    SCOPED_TRACE(c.tag);
    ScenarioOptions s = test_scenario("aggressive");
    for (SimLidarOptions& l : s.sensors.lidars) {
      l.layout = c.layout;
      l.stamp_position = c.stamp;
    }
    check_readback(write(s, BagFormat::kMcap, std::string("layout_") + c.tag));
  }
}

std::string run_command(const std::string& command, int& status) {
  std::string out;
  FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) {
    status = -1;
    return out;
  }
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof(buf), p)) out.append(buf, n);
  status = pclose(p);
  return out;
}

TEST(SimSequence, DebianRosbagReadsEveryScenario) {
  int status = 0;
  run_command("/usr/bin/python3 -c 'import rosbag, sensor_msgs.point_cloud2' 2>&1", status);
  if (status != 0) GTEST_SKIP() << "Debian's python3-rosbag and python3-sensor-msgs are not installed (scripts/setup.sh)";
  const std::string script_path = std::string(SLICT_TEST_TMP_DIR) + "/sim_read_bag.py";
  std::ofstream(script_path) << R"(import sys, rosbag
import sensor_msgs.point_cloud2 as pc2
for path in sys.argv[1:]:
    bag = rosbag.Bag(path)
    info = bag.get_type_and_topic_info().topics
    print('bag')
    for name in sorted(info):
        print('topic %s %s %d' % (name, info[name].msg_type, info[name].message_count))
    for topic, msg, t in bag.read_messages(topics=['/lidar0/points']):
        n = sum(1 for _ in pc2.read_points(msg, field_names=('x', 'y', 'z', 't', 'ring')))
        p = next(pc2.read_points(msg, field_names=('x', 'y', 'z', 't', 'ring')))
        print('cloud %d %d %d %.6f %.6f %.6f %d %d' % (msg.header.stamp.secs, msg.header.stamp.nsecs, n, p[0], p[1], p[2], p[3], p[4]))
        break
    for topic, msg, t in bag.read_messages(topics=['/imu/data']):
        print('imu %d %d %.9f' % (msg.header.stamp.secs, msg.header.stamp.nsecs, msg.linear_acceleration.z))
        break
)";
  std::vector<Written> bags;
  std::string paths;
  for (const std::string& name : scenario_names()) {
    bags.push_back(write(test_scenario(name), BagFormat::kRosbag1, name + "_py"));
    paths += " " + bags.back().out.bag_path;
  }
  const std::string out = run_command("/usr/bin/python3 " + script_path + paths + " 2>&1", status);
  ASSERT_EQ(status, 0) << out;
  std::string expected_all;
  for (const Written& w : bags) {
    const ScenarioOptions& s = w.scenario;
    auto sim = Simulation::create(s);
    ASSERT_TRUE(sim.ok());
    const SimSweep first = (*sim)->sweep(0, 0);
    const auto imu = (*sim)->imu();
    std::ostringstream expect;
    expect << "bag\n"
           << "topic /imu/data sensor_msgs/Imu " << w.stats.imu_samples << "\n"
           << "topic /lidar0/points sensor_msgs/PointCloud2 " << w.stats.sweeps[0] << "\n"
           << "topic /lidar1/points sensor_msgs/PointCloud2 " << w.stats.sweeps[1] << "\n";
    char line[256];
    const Point& p = first.cloud.points[0];
    std::snprintf(line, sizeof(line), "cloud %lld %lld %zu %.6f %.6f %.6f %d %d\n",
                  static_cast<long long>(first.cloud.stamp.sec_part()), static_cast<long long>(first.cloud.stamp.nsec_part()),
                  first.cloud.size(), static_cast<double>(p.x), static_cast<double>(p.y), static_cast<double>(p.z),
                  p.dt_ns, p.ring);
    expect << line;
    std::snprintf(line, sizeof(line), "imu %lld %lld %.9f\n", static_cast<long long>(imu[0].measured.stamp.sec_part()),
                  static_cast<long long>(imu[0].measured.stamp.nsec_part()), imu[0].measured.accel.z());
    expect << line;
    expected_all += expect.str();
  }
  EXPECT_EQ(out, expected_all);
}

#ifdef SLICT_DATA_BINARY
TEST(SimSequence, SlictDataReadsBothFormats) {
  for (const BagFormat format : {BagFormat::kRosbag1, BagFormat::kMcap}) {
    const Written w = write(test_scenario("corridor"), format, "slict_data");
    int status = 0;
    const std::string out = run_command(std::string(SLICT_DATA_BINARY) + " info --json " + w.out.bag_path + " 2>&1", status);
    ASSERT_EQ(status, 0) << out;
    const uint64_t total = w.stats.imu_samples + w.stats.sweeps[0] + w.stats.sweeps[1];
    EXPECT_NE(out.find("\"message_count\":" + std::to_string(total) + ","), std::string::npos) << out;
    EXPECT_NE(out.find("\"warnings\":[]"), std::string::npos) << out;
  }
}
#endif

std::string file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

TEST(SimSequence, DeterministicForASeedWhateverTheThreadCount) {
  ScenarioOptions s = short_scenario("urban_loop", 0.6, false);
  s.sensors.lidars[0].columns = 256;
  for (const BagFormat format : {BagFormat::kRosbag1, BagFormat::kMcap}) {
    const Written a = write(s, format, "det_a");
    Written b;
    {
      // One worker thread instead of all: the same bytes (counter-based random draws).
      const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
      b = write(s, format, "det_b");
    }
    ASSERT_FALSE(file_bytes(a.out.bag_path).empty());
    EXPECT_EQ(file_bytes(a.out.bag_path), file_bytes(b.out.bag_path));
    EXPECT_EQ(file_bytes(a.out.ground_truth_path), file_bytes(b.out.ground_truth_path));
    EXPECT_EQ(file_bytes(a.out.calibration_path), file_bytes(b.out.calibration_path));
    ScenarioOptions other = s;
    other.seed = 2;
    const Written c = write(other, format, "det_c");
    EXPECT_NE(file_bytes(a.out.bag_path), file_bytes(c.out.bag_path));
  }
}

}  // namespace
}  // namespace slict::sim
