// slict_record as a child process (its own DDS domain, test_domain(31)): messages of every recorded type published from this process,
// the recorder stopped with SIGINT/SIGTERM or --duration, and the MCAP read back with slict's reader and,
// when node and the pinned npm packages are there, with @mcap/core + @foxglove/rosmsg2-serialization
// (check_record.js), which decode every message with the schema text the recorder wrote.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "domains.hpp"
#include "process.hpp"
#include "record_types.hpp"
#include "slict/dds/convert.hpp"
#include "slict/dds/endpoint.hpp"
#include "slict/dds/keyframe_codec.hpp"
#include "slict/io/message_reader.hpp"
#include "slict/msgs/cdr.hpp"

namespace slict::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
constexpr uint32_t kDomain = slict::test::test_domain(31);

fs::path tmp_dir(const std::string& tag) {
  const fs::path d = fs::path(SLICT_TEST_TMP_DIR) / "dds" / tag;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

int64_t system_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// Numbers as JavaScript prints them, for the values used here (at most 6 significant digits).
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

std::vector<std::string> record_argv(const fs::path& out, const std::vector<std::string>& extra) {
  std::vector<std::string> a{SLICT_RECORD_BIN, "--out", out.string(), "--domain", std::to_string(kDomain)};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

bool wait_for_log(Child& c, const std::string& text, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (c.log().find(text) != std::string::npos) return true;
    if (!c.running()) return false;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

/// A cloud of `n` points x y z float32 with bytes that depend on `seed`.
msgs::PointCloud2Msg make_cloud(uint32_t n, uint8_t seed, const std::string& frame) {
  msgs::PointCloud2Msg m;
  m.header.stamp = Time::from_ns(1700000000000000000 + seed);
  m.header.frame_id = frame;
  m.width = n;
  for (uint32_t i = 0; i < 3; ++i) {
    m.fields.push_back({std::string(1, static_cast<char>('x' + i)), 4 * i, msgs::PointFieldMsg::kFloat32, 1});
  }
  m.point_step = 12;
  m.row_step = 12 * n;
  m.is_dense = true;
  m.data.resize(m.row_step);
  for (size_t i = 0; i < m.data.size(); ++i) m.data[i] = static_cast<uint8_t>(i * 7 + seed);
  return m;
}

msgs::ImuMsg make_imu(int i) {
  msgs::ImuMsg m;
  m.header.stamp = Time::from_sec_nsec(1700000000 + i, 250000000);
  m.header.frame_id = "imu_link";
  m.angular_velocity[0] = 0.125 * i;
  m.linear_acceleration[2] = 9.75;
  m.orientation_covariance[0] = -1;
  return m;
}

/// The pose of a nav_msgs/Odometry CDR body, read here field by field (XCDR1, little endian).
struct OdometryPose {
  std::string frame, child;
  double p[3] = {}, q[4] = {};
};
bool read_odometry(std::span<const uint8_t> d, OdometryPose& out) {
  if (d.size() < 4 || d[0] != 0x00 || d[1] != 0x01) return false;  // CDR_LE
  size_t pos = 4;
  const auto align = [&](size_t a) { pos = 4 + (pos - 4 + a - 1) / a * a; };
  const auto get = [&]<class T>(T& v) {  // a primitive, aligned to its size
    align(sizeof(T));
    if (pos + sizeof(T) > d.size()) return false;
    std::memcpy(&v, d.data() + pos, sizeof(T));
    pos += sizeof(T);
    return true;
  };
  const auto str = [&](std::string& s) {
    uint32_t n = 0;
    if (!get(n) || n == 0 || pos + n > d.size()) return false;
    s.assign(reinterpret_cast<const char*>(d.data() + pos), n - 1);
    pos += n;
    return true;
  };
  uint32_t sec = 0, nsec = 0;
  if (!get(sec) || !get(nsec) || !str(out.frame) || !str(out.child)) return false;
  for (double& v : out.p) {
    if (!get(v)) return false;
  }
  for (double& v : out.q) {
    if (!get(v)) return false;
  }
  return true;
}

#ifdef SLICT_NODE_EXECUTABLE
/// Runs check_record.js on `file`; its exit status, and its output in `out`.
int run_check_record(const fs::path& file, std::string& out) {
  const fs::path log = file.parent_path() / "check_record.log";
  const std::string cmd = "NODE_PATH='" + std::string(SLICT_NODE_PATH) + "' '" + SLICT_NODE_EXECUTABLE + "' '" +
                          SLICT_RECORD_SCRIPTS + "/check_record.js' '" + file.string() + "' > '" + log.string() +
                          "' 2>&1";
  const int status = std::system(cmd.c_str());
  std::stringstream ss;
  ss << std::ifstream(log).rdbuf();
  out = ss.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
#endif

TEST(DdsRecordTypes, DefinitionsAppendEachDependencyOnceDepthFirstInSortedOrder) {
  const std::string odom = record::ros2msg_definition("nav_msgs/msg/Odometry");
  std::vector<std::string> order;
  std::istringstream in(odom);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("MSG: ", 0) == 0) order.push_back(line.substr(5));
  }
  const std::vector<std::string> want{"geometry_msgs/PoseWithCovariance", "geometry_msgs/Pose", "geometry_msgs/Point",
                                      "geometry_msgs/Quaternion", "geometry_msgs/TwistWithCovariance",
                                      "geometry_msgs/Twist", "geometry_msgs/Vector3", "std_msgs/Header",
                                      "builtin_interfaces/Time"};
  EXPECT_EQ(order, want);
  EXPECT_EQ(odom.find("std_msgs/Header header\nstring child_frame_id\n"), odom.find("std_msgs/Header header"));
  EXPECT_NE(odom.find("\n\n" + std::string(80, '=') + "\nMSG: geometry_msgs/PoseWithCovariance\n"), std::string::npos);
  for (const std::string& type : record::type_names()) {
    const record::RecordType* t = record::find_type(type);
    ASSERT_NE(t, nullptr) << type;
    EXPECT_FALSE(t->definition.empty()) << type;
    EXPECT_EQ(t->definition.find("MSG: " + type.substr(0, type.find('/')) + type.substr(type.rfind('/'))),
              std::string::npos)
        << type << " lists itself";
  }
  const std::string kf = record::find_type("slict_msgs/msg/Keyframe")->definition;
  for (const char* dep : {"MSG: slict_msgs/OdometryFrame", "MSG: sensor_msgs/PointCloud2", "MSG: sensor_msgs/PointField",
                          "MSG: geometry_msgs/Pose\n", "MSG: std_msgs/Header", "MSG: builtin_interfaces/Time"}) {
    EXPECT_NE(kf.find(dep), std::string::npos) << dep;
  }
  EXPECT_NE(record::find_type("slict_msgs/msg/Correction")->definition.find("slict_msgs/KeyframePose[] poses"),
            std::string::npos);
}

TEST(DdsRecord, UnknownTopicsAndTypesAreErrorsNamingThem) {
  const fs::path dir = tmp_dir("record_errors");
  struct Case {
    std::vector<std::string> topics;
    std::string message;
  };
  for (const Case& c : {Case{{"/slict/odometry", "/lidar0/points"}, "unknown topic '/lidar0/points'"},
                        Case{{"/imu/data:sensor_msgs/msg/Imuu"}, "unknown message type 'sensor_msgs/msg/Imuu'"},
                        Case{{"/slict/map:sensor_msgs/msg/Imu"}, "'/slict/map' is sensor_msgs/msg/PointCloud2"},
                        Case{{"/tf", "/tf"}, "'/tf' given twice"}}) {
    std::vector<std::string> extra{"--topics"};
    extra.insert(extra.end(), c.topics.begin(), c.topics.end());
    Child rec(record_argv(dir / "x.mcap", extra), (dir / "record.log").string());
    EXPECT_EQ(rec.wait(10s), 1) << rec.log();
    EXPECT_NE(rec.log().find(c.message), std::string::npos) << rec.log();
  }
}

TEST(DdsRecord, DurationAndSigtermFinishTheFile) {
  const fs::path dir = tmp_dir("record_stop");
  const std::vector<std::string> topics{"--topics", "/record_test/idle:sensor_msgs/msg/Imu"};
  {
    std::vector<std::string> extra = topics;
    extra.insert(extra.end(), {"--duration", "1"});
    const auto t0 = std::chrono::steady_clock::now();
    Child rec(record_argv(dir / "duration.mcap", extra), (dir / "duration.log").string());
    ASSERT_EQ(rec.wait(15s), 0) << rec.log();
    EXPECT_GE(std::chrono::steady_clock::now() - t0, 1s);
    EXPECT_NE(rec.log().find("0 messages"), std::string::npos) << rec.log();
    EXPECT_NE(rec.log().find("stopped by --duration"), std::string::npos) << rec.log();
  }
  {
    Child rec(record_argv(dir / "sigterm.mcap", topics), (dir / "sigterm.log").string());
    ASSERT_TRUE(wait_for_log(rec, "recording 1 topics", 15s)) << rec.log();
    rec.signal(SIGTERM);
    ASSERT_EQ(rec.wait(2s), 0) << rec.log();
    EXPECT_NE(rec.log().find("stopped by SIGTERM"), std::string::npos) << rec.log();
  }
  for (const char* f : {"duration.mcap", "sigterm.mcap"}) {
    auto bag = io::open_bag((dir / f).string());
    ASSERT_TRUE(bag.ok()) << f << ": " << bag.error().to_string();
    ASSERT_EQ((*bag)->topics().size(), 1u) << f;
    EXPECT_EQ((*bag)->topics()[0].name, "/record_test/idle");
    EXPECT_EQ((*bag)->topics()[0].type, "sensor_msgs/msg/Imu");
    EXPECT_EQ((*bag)->topics()[0].message_count, 0u);
  }
}

TEST(DdsRecord, RecordsSlictAndSensorTopicsAsReceived) {
  const fs::path dir = tmp_dir("record_all");
  const fs::path out = dir / "run.mcap";
  dds::ParticipantOptions po;
  po.domain = kDomain;
  po.name = "test_record";
  auto participant = dds::Participant::create(po);
  ASSERT_TRUE(participant.ok()) << participant.error().to_string();
  const dds::Participant& p = **participant;
  using dds::QosProfile;
  auto odom_w = dds::Writer<dds::OdometryDds>::create(p, dds::ros_topic("/slict/odometry"), QosProfile::kOdometry);
  auto tf_w = dds::Writer<dds::TFMessageDds>::create(p, dds::ros_topic("/tf"), QosProfile::kOdometry);
  auto path_w = dds::Writer<dds::PathDds>::create(p, dds::ros_topic("/slict/path"), QosProfile::kOdometry);
  auto kf_w = dds::Writer<dds::KeyframeDds>::create(p, dds::ros_topic("/slict/keyframes"), QosProfile::kKeyframes);
  auto corr_w =
      dds::Writer<dds::CorrectionDds>::create(p, dds::ros_topic("/slict/corrected_poses"), QosProfile::kCorrections);
  auto map_w = dds::Writer<dds::PointCloud2Dds>::create(p, dds::ros_topic("/slict/map"), QosProfile::kMapSnapshot);
  auto lidar_w = dds::Writer<dds::PointCloud2Dds>::create(p, dds::ros_topic("/lidar0/points"), QosProfile::kPlayback);
  auto imu_w = dds::Writer<dds::ImuDds>::create(p, dds::ros_topic("/imu/data"), QosProfile::kSensorData);
  for (const bool ok : {odom_w.ok(), tf_w.ok(), path_w.ok(), kf_w.ok(), corr_w.ok(), map_w.ok(), lidar_w.ok(),
                        imu_w.ok()}) {
    ASSERT_TRUE(ok);
  }
  std::map<std::string, std::vector<std::string>> expected;  // check_record.js's lines per topic

  // Before the recorder exists: corrections and the map are transient local, so it gets the correction
  // and the newest of the two map snapshots (the writer keeps the last one).
  Correction c1;
  c1.robot_id = 3;
  c1.sequence = 1;
  c1.epoch = 1;
  c1.T_world_epoch = Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0.25, 0));
  c1.poses.push_back(KeyframePose{10, Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(7.5, 0, 0))});
  {
    const dds::CorrectionView v(c1, Time::from_ns(1700000000000000000), "map");
    ASSERT_TRUE(corr_w->write(v.msg).ok());
    expected["/slict/corrected_poses"].push_back("correction 3 1 1 0.25 10:7.5");
  }
  const msgs::PointCloud2Msg map_old = make_cloud(10, 1, "map"), map_new = make_cloud(20, 2, "map");
  for (const auto* m : {&map_old, &map_new}) {
    const dds::PointCloud2View v(*m);
    ASSERT_TRUE(map_w->write(v.msg()).ok());
  }
  expected["/slict/map"].push_back("cloud map 20 12 240 " + std::to_string(map_new.data.back()));

  const int64_t t_start = system_ns();
  Child rec(record_argv(out, {"--topics", "/slict/odometry,/tf,/slict/path,/slict/keyframes", "/slict/corrected_poses",
                              "/slict/map", "/lidar0/points:sensor_msgs/msg/PointCloud2",
                              "/imu/data:sensor_msgs/msg/Imu"}),
            (dir / "record.log").string());
  const Duration match = Duration::seconds(20);
  ASSERT_TRUE(odom_w->wait_for_readers(1, match)) << rec.log();
  for (const bool ok : {tf_w->wait_for_readers(1, match), path_w->wait_for_readers(1, match),
                        kf_w->wait_for_readers(1, match), corr_w->wait_for_readers(1, match),
                        map_w->wait_for_readers(1, match), lidar_w->wait_for_readers(1, match),
                        imu_w->wait_for_readers(1, match)}) {
    ASSERT_TRUE(ok) << rec.log();
  }
  ASSERT_TRUE(wait_for_log(rec, "recording 8 topics", 10s)) << rec.log();
  // The writers saw the recorder's readers; give its readers time to see the writers too (best effort).
  std::this_thread::sleep_for(1s);

  for (int i = 0; i < 5; ++i) {
    const Pose T(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1.5 + i, -2.25, 0.5 * i));
    const dds::OdometryView v(Time::from_ns(1700000000000000000 + i * 100000000LL), T, Eigen::Vector3d(1, 0, 0),
                              Eigen::Vector3d::Zero(), "odom", "body");
    ASSERT_TRUE(odom_w->write(v.msg).ok());
    expected["/slict/odometry"].push_back("odometry odom body " + num(1.5 + i) + " -2.25 " + num(0.5 * i) + " 1");
  }
  for (int i = 0; i < 3; ++i) {
    const dds::TransformView v(Time::from_ns(1700000000000000000 + i), Pose(Eigen::Quaterniond::Identity(),
                                                                             Eigen::Vector3d(3 + i, 0, 0)),
                               "odom", "body");
    ASSERT_TRUE(tf_w->write(v.msg).ok());
    expected["/tf"].push_back("tf 1 odom body " + num(3 + i));
  }
  for (int n = 1; n <= 2; ++n) {
    std::vector<StampedPose> poses;
    for (int j = 0; j < n; ++j) {
      poses.push_back({Time::from_ns(1700000000000000000 + j),
                       Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.5 * j, 0, 0))});
    }
    const dds::PathView v(poses, "map");
    ASSERT_TRUE(path_w->write(v.msg).ok());
    expected["/slict/path"].push_back("path map " + std::to_string(n) + " " + num(0.5 * (n - 1)));
  }
  for (int k = 0; k < 2; ++k) {
    Keyframe kf;
    kf.id = 10 + static_cast<uint64_t>(k);
    kf.robot_id = 3;
    kf.stamp = Time::from_ns(1700000000000000000 + k);
    kf.frame.epoch = 1;
    kf.T_world_body = Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(7.5 + k, 0, 0));
    auto cloud = std::make_shared<PointCloud>();
    cloud->stamp = kf.stamp;
    cloud->frame_id = "body";
    for (int i = 0; i < 50; ++i) {
      Point pt;
      pt.x = static_cast<float>(i);
      pt.dt_ns = i * 1000;
      cloud->points.push_back(pt);
    }
    kf.cloud_body = cloud;
    auto v = dds::KeyframeView::create(kf, "odom");
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    ASSERT_TRUE(kf_w->write((*v)->msg).ok());
    std::string fields;
    for (const auto& f : (*v)->cloud.fields) fields += (fields.empty() ? "" : ",") + f.name;
    expected["/slict/keyframes"].push_back("keyframe 3 " + std::to_string(10 + k) + " 1 " + num(7.5 + k) + " 0 50 " +
                                           fields);
  }
  Correction c2 = c1;
  c2.sequence = 2;
  c2.poses.push_back(KeyframePose{11, Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(8.5, 0, 0))});
  {
    const dds::CorrectionView v(c2, Time::from_ns(1700000000000000001), "map");
    ASSERT_TRUE(corr_w->write(v.msg).ok());
    expected["/slict/corrected_poses"].push_back("correction 3 2 1 0.25 10:7.5,11:8.5");
  }
  const std::vector<msgs::PointCloud2Msg> scans{make_cloud(100, 3, "lidar0"), make_cloud(2000, 4, "lidar0")};
  for (const auto& m : scans) {
    const dds::PointCloud2View v(m);
    ASSERT_TRUE(lidar_w->write(v.msg()).ok());
    expected["/lidar0/points"].push_back("cloud lidar0 " + std::to_string(m.width) + " 12 " +
                                         std::to_string(m.data.size()) + " " + std::to_string(m.data.back()));
  }
  std::vector<msgs::ImuMsg> imus;
  for (int i = 0; i < 5; ++i) {
    imus.push_back(make_imu(i));
    const dds::ImuDds msg = dds::to_dds(imus.back());
    ASSERT_TRUE(imu_w->write(msg).ok());
    expected["/imu/data"].push_back("imu imu_link " + std::to_string(1700000000 + i) + " " + num(0.125 * i) + " 9.75");
    std::this_thread::sleep_for(10ms);
  }
  for (dds_entity_t w : {odom_w->handle(), tf_w->handle(), path_w->handle(), kf_w->handle(), corr_w->handle(),
                         lidar_w->handle()}) {
    EXPECT_EQ(dds_wait_for_acks(w, DDS_SECS(10)), DDS_RETCODE_OK);
  }
  std::this_thread::sleep_for(300ms);  // the best-effort IMU samples

  rec.signal(SIGINT);
  const auto exit_code = rec.wait(2s);
  ASSERT_TRUE(exit_code.has_value()) << "slict_record did not stop within 2 s of SIGINT\n" << rec.log();
  ASSERT_EQ(*exit_code, 0) << rec.log();
  const int64_t t_end = system_ns();
  EXPECT_NE(rec.log().find("slict_record: 22 messages"), std::string::npos) << rec.log();
  EXPECT_NE(rec.log().find("/slict/odometry 5, /tf 3, /slict/path 2, /slict/keyframes 2, /slict/corrected_poses 2, "
                           "/slict/map 1, /lidar0/points 2, /imu/data 5"),
            std::string::npos)
      << rec.log();
  EXPECT_NE(rec.log().find("stopped by SIGINT"), std::string::npos) << rec.log();

  // slict's own reader.
  auto bag = io::open_bag(out.string());
  ASSERT_TRUE(bag.ok()) << bag.error().to_string();
  const std::map<std::string, std::string> types{{"/slict/odometry", "nav_msgs/msg/Odometry"},
                                                 {"/tf", "tf2_msgs/msg/TFMessage"},
                                                 {"/slict/path", "nav_msgs/msg/Path"},
                                                 {"/slict/keyframes", "slict_msgs/msg/Keyframe"},
                                                 {"/slict/corrected_poses", "slict_msgs/msg/Correction"},
                                                 {"/slict/map", "sensor_msgs/msg/PointCloud2"},
                                                 {"/lidar0/points", "sensor_msgs/msg/PointCloud2"},
                                                 {"/imu/data", "sensor_msgs/msg/Imu"}};
  ASSERT_EQ((*bag)->topics().size(), types.size());
  for (const io::TopicInfo& t : (*bag)->topics()) {
    ASSERT_TRUE(types.count(t.name)) << t.name;
    EXPECT_EQ(t.type, types.at(t.name)) << t.name;
    EXPECT_EQ(t.encoding, io::Encoding::kCdr) << t.name;
    EXPECT_EQ(t.definition, record::find_type(t.type)->definition) << t.name;
    EXPECT_EQ(t.message_count, expected[t.name].size()) << t.name;
  }
  std::map<std::string, std::vector<std::vector<uint8_t>>> data;  // copies: read()'s spans live during the call
  std::map<std::string, int64_t> last_time;
  ASSERT_TRUE((*bag)
                  ->read({},
                         [&](const io::Message& m) -> Status {
                           const std::string& name = m.topic->name;
                           EXPECT_GE(m.log_time.ns(), t_start) << name;
                           EXPECT_LE(m.log_time.ns(), t_end) << name;
                           EXPECT_GE(m.log_time.ns(), last_time[name]) << name;
                           last_time[name] = m.log_time.ns();
                           data[name].emplace_back(m.data.begin(), m.data.end());
                           return ok_status();
                         })
                  .ok());
  for (const auto& [name, bodies_of] : data) {
    for (const auto& b : bodies_of) {
      ASSERT_GE(b.size(), 4u) << name;
      EXPECT_EQ(b[0], 0x00) << name;  // CDR little endian, the encapsulation header as sent
      EXPECT_EQ(b[1], 0x01) << name;
      EXPECT_EQ(b.size() % 4, 0u) << name;
    }
  }
  ASSERT_EQ(data["/imu/data"].size(), imus.size());
  for (size_t i = 0; i < imus.size(); ++i) {
    const auto& b = data["/imu/data"][i];
    auto m = msgs::decode_imu_cdr(b);
    ASSERT_TRUE(m.ok()) << m.error().to_string();
    EXPECT_EQ(m->header.stamp.ns(), imus[i].header.stamp.ns());
    EXPECT_EQ(m->header.frame_id, "imu_link");
    EXPECT_EQ(m->angular_velocity[0], imus[i].angular_velocity[0]);
    EXPECT_EQ(m->linear_acceleration[2], 9.75);
    EXPECT_EQ(m->orientation_covariance[0], -1);
    // Byte for byte what an independent CDR encoder makes of the same message: nothing re-encoded.
    EXPECT_EQ(b, msgs::encode_imu_cdr(imus[i]));
  }
  const auto check_clouds = [&](const std::string& topic, const std::vector<const msgs::PointCloud2Msg*>& want) {
    ASSERT_EQ(data[topic].size(), want.size()) << topic;
    for (size_t i = 0; i < want.size(); ++i) {
      auto m = msgs::decode_pointcloud2_cdr(data[topic][i]);
      ASSERT_TRUE(m.ok()) << topic << ": " << m.error().to_string();
      EXPECT_EQ(m->header.stamp.ns(), want[i]->header.stamp.ns()) << topic;
      EXPECT_EQ(m->header.frame_id, want[i]->header.frame_id) << topic;
      EXPECT_EQ(m->width, want[i]->width) << topic;
      ASSERT_EQ(m->fields.size(), 3u) << topic;
      EXPECT_EQ(m->fields[2].name, "z") << topic;
      EXPECT_EQ(m->fields[2].offset, 8u) << topic;
      EXPECT_EQ(m->point_step, 12u) << topic;
      EXPECT_TRUE(m->data == want[i]->data) << topic;
    }
  };
  check_clouds("/lidar0/points", {&scans[0], &scans[1]});
  check_clouds("/slict/map", {&map_new});
  ASSERT_EQ(data["/slict/odometry"].size(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    OdometryPose pose;
    ASSERT_TRUE(read_odometry(data["/slict/odometry"][i], pose)) << i;
    EXPECT_EQ(pose.frame, "odom");
    EXPECT_EQ(pose.child, "body");
    EXPECT_EQ(pose.p[0], 1.5 + static_cast<double>(i));
    EXPECT_EQ(pose.p[1], -2.25);
    EXPECT_EQ(pose.p[2], 0.5 * static_cast<double>(i));
    EXPECT_EQ(pose.q[0], 0.0);
    EXPECT_EQ(pose.q[3], 1.0);
  }

  // The independent reader: @mcap/core and the npm CDR decoder, with the schemas' own texts.
#ifdef SLICT_NODE_EXECUTABLE
  std::string npm;
  ASSERT_EQ(run_check_record(out, npm), 0) << npm;
  std::string want;
  for (const auto& [name, lines] : expected) {  // std::map: topic order, as the script sorts
    want += name + " " + types.at(name) + " " + std::to_string(lines.size()) + "\n";
    for (const std::string& l : lines) want += "  " + l + "\n";
  }
  EXPECT_EQ(npm, want);
#else
  std::printf("note: node/npm not found, the @mcap/core cross-check was not built\n");
#endif
}

}  // namespace
}  // namespace slict::test
