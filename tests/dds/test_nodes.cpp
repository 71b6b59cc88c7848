// The component executables as separate processes over DDS on loopback, against slict_offline on the same
// bag and configuration. Each test has its own domain id, starts and stops its own processes (bounded
// waits; the Child destructor kills what is left).
#include <unistd.h>

#include <map>

#include "node_fixture.hpp"

namespace slict::test {
namespace {

std::vector<std::string> play_argv(const Sequence& s, uint32_t domain, double rate, int subscribers = 1) {
  return {SLICT_PLAY_BIN, s.bag, "--domain", std::to_string(domain), "--rate", std::to_string(rate),
          "--wait-for-subscribers", std::to_string(subscribers), "--quiet"};
}

TEST(DdsNodes, TheOdometryProcessPublishesSlictOfflinesPosesPoseForPose) {
  constexpr uint32_t kDomain = slict::test::test_domain(21);
  const fs::path dir = tmp_dir("odometry_only");
  const Sequence seq = simulate("urban_loop", 20.0, dir);
  run_offline(seq, dir / "offline", {"--no-loop"});
  const auto reference = read_tum(dir / "offline" / "odometry.tum");
  ASSERT_GT(reference.size(), 150u);

  Listener listener(kDomain);
  Child odometry(node_argv(SLICT_ODOMETRY_BIN, kDomain, dir / "odometry", {"--sensor-qos", "playback"}),
                 (dir / "odometry.log").string());
  Child play(play_argv(seq, kDomain, 2.0), (dir / "play.log").string());
  ASSERT_EQ(play.wait(120s).value_or(-1), 0) << play.log();
  // The last scan may wait in the odometry for data that would come after it: stopping it processes what is
  // left, as slict_offline does at the end of the bag.
  ASSERT_TRUE(Listener::wait_until([&] { return listener.odometry_count() + 2 >= reference.size(); }, 240s))
      << listener.odometry_count() << " of " << reference.size() << " poses\n" << odometry.log();
  listener.wait_settled(1s, 10s);
  const std::string log = stop(odometry);
  Listener::wait_until([&] { return listener.odometry_count() >= reference.size(); }, 2s);
  EXPECT_NE(log.find("odometry (robot 0):"), std::string::npos) << log;

  const auto received = listener.poses();
  ASSERT_EQ(received.size(), reference.size());
  double worst = 0;
  for (size_t i = 0; i < reference.size(); ++i) {
    ASSERT_EQ(received[i].stamp.ns(), reference[i].stamp.ns()) << i;
    worst = std::max(worst, (received[i].pose.p - reference[i].pose.p).norm());
    EXPECT_LT(received[i].pose.q.angularDistance(reference[i].pose.q), 1e-4) << i;
  }
  std::printf("odometry over DDS vs slict_offline: %zu poses, largest position difference %.3g m\n", received.size(), worst);
  EXPECT_LT(worst, 1e-3);
  // The component's own --out file is the same trajectory.
  const auto written = read_tum(dir / "odometry" / "odometry.tum");
  EXPECT_EQ(written.size(), reference.size());
}

struct ThreeProcessRun {
  double ate = 0;
  double largest_move_left = 0;  // m: the map server's keyframes against the loop server's final pose graph
  size_t compared_with_graph = 0;
  long odometry_corrections = 0, map_corrections = 0, map_keyframes = 0, odometry_keyframes = 0;
};

/// slict_play of the block loop into the three executables (or slict_container with all three).
ThreeProcessRun run_three(const Sequence& seq, const fs::path& dir, uint32_t domain, bool container) {
  ThreeProcessRun out;
  Listener listener(domain);
  std::vector<Child> nodes;
  if (container) {
    nodes.emplace_back(node_argv(SLICT_CONTAINER_BIN, domain, dir / "container",
                                 {"--components", "odometry,map_server,loop_server", "--sensor-qos", "playback"}),
                       (dir / "container.log").string());
  } else {
    nodes.emplace_back(node_argv(SLICT_MAP_SERVER_BIN, domain, dir / "map"), (dir / "map.log").string());
    nodes.emplace_back(node_argv(SLICT_LOOP_SERVER_BIN, domain, dir / "loop"), (dir / "loop.log").string());
    nodes.emplace_back(node_argv(SLICT_ODOMETRY_BIN, domain, dir / "odometry", {"--sensor-qos", "playback"}),
                       (dir / "odometry.log").string());
  }
  // The keyframe topic's subscribers (map and loop server, and the listener) are up before the data flows.
  auto probe = dds::Writer<dds::KeyframeDds>::create(listener.participant(), "rt/slict/keyframes", dds::QosProfile::kKeyframes);
  EXPECT_TRUE(probe.ok());
  EXPECT_TRUE(probe->wait_for_readers(3, Duration::seconds(30)));
  Child play(play_argv(seq, domain, 1.5), (dir / "play.log").string());
  EXPECT_EQ(play.wait(180s).value_or(-1), 0) << play.log();
  listener.wait_settled(6s, 240s);
  listener.wait_map_server_caught_up(5s, 180s);
  // The odometry first: its last keyframes come when it stops; then the servers, once they have them.
  std::string logs = stop(nodes.back());
  if (!container) {
    listener.wait_map_server_caught_up(3s, 60s);
    for (size_t i = 0; i + 1 < nodes.size(); ++i) logs += stop(nodes[i]);
  }
  out.odometry_corrections = summary_number(logs, "odometry (robot 0):", "corrections applied");
  out.odometry_keyframes = summary_number(logs, "odometry (robot 0):", "keyframes");
  out.map_corrections = summary_number(logs, "map server:", "corrections applied");
  out.map_keyframes = summary_number(logs, "map server:", "keyframes");
  const fs::path map_dir = dir / (container ? "container" : "map");
  const auto map_keyframes = read_tum(map_dir / "keyframes.tum");
  out.ate = ate(map_keyframes, seq.gt);
  // The loop server's final pose graph, keyframe by keyframe (the same stamps: one robot).
  const auto graph = read_tum(dir / (container ? "container" : "loop") / "pose_graph.tum");
  std::map<int64_t, Eigen::Vector3d> graph_at;
  for (const StampedPose& g : graph) graph_at[g.stamp.ns()] = g.pose.p;
  for (const StampedPose& k : map_keyframes) {
    const auto it = graph_at.find(k.stamp.ns());
    if (it == graph_at.end()) continue;
    ++out.compared_with_graph;
    out.largest_move_left = std::max(out.largest_move_left, (k.pose.p - it->second).norm());
  }
  std::printf("%s: %ld keyframes in the map (%ld made), corrections %ld (odometry) / %ld (map server), ATE %.4f m; "
              "%zu keyframes within %.4f m of the loop server's pose graph\n",
              container ? "container" : "three processes", out.map_keyframes, out.odometry_keyframes,
              out.odometry_corrections, out.map_corrections, out.ate, out.compared_with_graph,
              out.largest_move_left);
  return out;
}

class DdsLoop : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // ctest runs each test of this suite in its own process, maybe two at once: each has its own folder.
    dir_ = new fs::path(process_tmp_dir("loop"));
    seq_ = new Sequence(simulate(block_loop_scenario(*dir_), 40.0, *dir_));
    run_offline(*seq_, *dir_ / "offline", {});
    offline_ate_ = ate(read_tum(*dir_ / "offline" / "keyframes.tum"), seq_->gt);
    std::printf("slict_offline with loop closure: keyframe ATE %.4f m\n", offline_ate_);
  }
  static void TearDownTestSuite() {
    delete seq_;
    delete dir_;
  }
  static fs::path* dir_;
  static Sequence* seq_;
  static double offline_ate_;
};
fs::path* DdsLoop::dir_ = nullptr;
Sequence* DdsLoop::seq_ = nullptr;
double DdsLoop::offline_ate_ = 0;

/// Corrections reached the odometry and the map server, no keyframe was lost, the map server holds the loop
/// server's corrected poses, and its keyframe ATE is near slict_offline's on the same bag and configuration.
///
/// The map against the pose graph does not depend on timing: a correction carries every keyframe's pose and
/// the map server moves a keyframe once its pose differs by loop.apply.min_translation (2 mm, the default sim.yaml keeps) or
/// more, so every keyframe ends within that of the graph's final pose (corrections here move keyframes by up to
/// 3.4 cm: one the map server missed shows). The ATE does depend on timing: over DDS a correction reaches the
/// odometry keyframes after the loop it closes, and the keyframes made meanwhile move rigidly with their frame
/// (odometry_epochs.hpp). slict_offline runs lock step (2.3 mm here); the in-process model of that delay
/// (tests/offline LoopAsync) gives 2.6-2.9 mm for delays of 1 to 40 keyframes, and this run measured 2.4 mm on
/// an idle machine and 3.1-3.2 mm beside a second DDS test (ctest -j2) or two busy loops. Without loop closure
/// the odometry gives 2.8 mm on this short loop: the ATE bar (1.6 x, over the 1.39 x measured beside another test)
/// bounds the cost of the delay; the graph
/// comparison is what shows the corrections arrived.
void expect_like_offline(const ThreeProcessRun& r, double offline_ate) {
  EXPECT_GE(r.odometry_corrections, 1);
  EXPECT_GE(r.map_corrections, 1);
  EXPECT_EQ(r.map_keyframes, r.odometry_keyframes);
  EXPECT_EQ(r.compared_with_graph, static_cast<size_t>(r.map_keyframes));
  EXPECT_LE(r.largest_move_left, 0.002 + 1e-6);
  EXPECT_LE(r.ate, 1.6 * offline_ate) << "offline " << offline_ate;
}

TEST_F(DdsLoop, ThreeProcessesCorrectTheMapLikeSlictOffline) {
  expect_like_offline(run_three(*seq_, tmp_dir("loop_three"), slict::test::test_domain(22), false), offline_ate_);
}

TEST_F(DdsLoop, TheContainerGivesTheSame) {
  expect_like_offline(run_three(*seq_, tmp_dir("loop_container"), slict::test::test_domain(23), true), offline_ate_);
}

TEST_F(DdsLoop, AKilledLoopServerCostsNoKeyframeAndARestartedOneResumes) {
  constexpr uint32_t kDomain = slict::test::test_domain(24);
  const fs::path dir = tmp_dir("loop_kill");
  Listener listener(kDomain);
  Child map(node_argv(SLICT_MAP_SERVER_BIN, kDomain, dir / "map"), (dir / "map.log").string());
  auto loop = std::make_unique<Child>(node_argv(SLICT_LOOP_SERVER_BIN, kDomain, dir / "loop"), (dir / "loop.log").string());
  Child odometry(node_argv(SLICT_ODOMETRY_BIN, kDomain, dir / "odometry", {"--sensor-qos", "playback"}),
                 (dir / "odometry.log").string());
  auto probe = dds::Writer<dds::KeyframeDds>::create(listener.participant(), "rt/slict/keyframes", dds::QosProfile::kKeyframes);
  ASSERT_TRUE(probe.ok());
  ASSERT_TRUE(probe->wait_for_readers(3, Duration::seconds(30)));
  Child play(play_argv(*seq_, kDomain, 1.5), (dir / "play.log").string());
  // Kill the loop server once a third of the keyframes went out; restart it a few seconds later.
  ASSERT_TRUE(Listener::wait_until([&] { return listener.keyframe_count() >= 12; }, 120s));
  loop->signal(SIGKILL);
  EXPECT_EQ(loop->wait(5s).value_or(-1), 128 + SIGKILL);
  const size_t at_kill = listener.keyframe_count();
  std::this_thread::sleep_for(3s);
  Child restarted(node_argv(SLICT_LOOP_SERVER_BIN, kDomain, dir / "loop2"), (dir / "loop2.log").string());
  EXPECT_EQ(play.wait(180s).value_or(-1), 0) << play.log();
  listener.wait_settled(6s, 240s);
  listener.wait_map_server_caught_up(5s, 180s);
  const std::string odom_log = stop(odometry);
  listener.wait_map_server_caught_up(3s, 60s);
  const std::string map_log = stop(map);
  const std::string loop_log = stop(restarted);
  const long made = summary_number(odom_log, "odometry (robot 0):", "keyframes");
  const long published = summary_number(odom_log, "odometry (robot 0):", "published");
  const long in_map = summary_number(map_log, "map server:", "keyframes");
  const long resumed = summary_number(loop_log, "loop server:", "keyframes");
  std::printf("loop server killed after %zu keyframes: %ld made, %ld published, %ld in the map, %ld in the restarted loop server\n",
              at_kill, made, published, in_map, resumed);
  // Every keyframe once, and the re-sends of those the map server had not acknowledged yet (the default
  // delivery keeps them until it does; a restarted loop server is a new reader and gets the waiting ones).
  const long resent = summary_number(odom_log, "odometry (robot 0):", "re-sent");
  EXPECT_GT(made, 30);
  EXPECT_EQ(published, made + resent);
  EXPECT_EQ(summary_number(odom_log, "odometry (robot 0):", "lost"), 0) << odom_log;
  EXPECT_EQ(in_map, made);
  EXPECT_GT(resumed, 0);
  EXPECT_LT(resumed, made);
}

TEST(DdsNodes, BadSamplesOnTheWireAreCountedAndReported) {
  constexpr uint32_t kDomain = slict::test::test_domain(25);
  const fs::path dir = tmp_dir("bad_samples");
  Listener listener(kDomain);
  Child odometry(node_argv(SLICT_ODOMETRY_BIN, kDomain, dir / "odometry", {"--sensor-qos", "playback"}),
                 (dir / "odometry.log").string());
  Child map(node_argv(SLICT_MAP_SERVER_BIN, kDomain, dir / "map"), (dir / "map.log").string());
  const dds::Participant& p = listener.participant();
  auto clouds = dds::Writer<dds::PointCloud2Dds>::create(p, "rt/lidar0/points", dds::QosProfile::kPlayback);
  auto imu = dds::Writer<dds::ImuDds>::create(p, "rt/imu/data", dds::QosProfile::kPlayback);
  auto keyframes = dds::Writer<dds::KeyframeDds>::create(p, "rt/slict/keyframes", dds::QosProfile::kKeyframes);
  ASSERT_TRUE(clouds.ok() && imu.ok() && keyframes.ok());
  ASSERT_TRUE(clouds->wait_for_readers(1, Duration::seconds(30)));
  ASSERT_TRUE(imu->wait_for_readers(1, Duration::seconds(30)));
  ASSERT_TRUE(keyframes->wait_for_readers(2, Duration::seconds(30)));  // the map server and the listener

  // A PointCloud2 whose fields do not fit its point_step.
  msgs::PointCloud2Msg cloud;
  cloud.header.stamp = Time::from_ns(1000000000);
  cloud.width = 10;
  cloud.fields = {{"x", 0, msgs::PointFieldMsg::kFloat32, 1}, {"y", 4, msgs::PointFieldMsg::kFloat32, 1},
                  {"z", 8, msgs::PointFieldMsg::kFloat32, 1}, {"t", 12, msgs::PointFieldMsg::kUint32, 1}};
  cloud.point_step = 12;
  cloud.row_step = 120;
  cloud.data.assign(120, 0);
  ASSERT_TRUE(clouds->write(dds::PointCloud2View(cloud).msg()).ok());
  // IMU: a NaN sample, then 1.000 s, a duplicate of it and an older one.
  msgs::ImuMsg s;
  s.linear_acceleration[2] = 9.81;
  s.header.stamp = Time::from_ns(1000000000);
  s.angular_velocity[1] = std::nan("");
  ASSERT_TRUE(imu->write(dds::to_dds(s)).ok());
  s.angular_velocity[1] = 0;
  ASSERT_TRUE(imu->write(dds::to_dds(s)).ok());
  ASSERT_TRUE(imu->write(dds::to_dds(s)).ok());
  s.header.stamp = Time::from_ns(900000000);
  ASSERT_TRUE(imu->write(dds::to_dds(s)).ok());
  // Keyframes: one of a robot the map server does not serve, one good one twice.
  Keyframe kf;
  kf.id = 1;
  kf.stamp = Time::from_ns(1000000000);
  auto pc = std::make_shared<PointCloud>();
  for (int i = 0; i < 100; ++i) pc->points.push_back(Point{float(i % 10), float(i / 10), 1.f, 0.f, 0, 0, 0});
  kf.cloud_body = pc;
  kf.robot_id = 9;
  auto unknown = dds::KeyframeView::create(kf, "odom");
  ASSERT_TRUE(unknown.ok());
  ASSERT_TRUE(keyframes->write((*unknown)->msg).ok());
  kf.robot_id = 0;
  auto good = dds::KeyframeView::create(kf, "odom");
  ASSERT_TRUE(good.ok());
  ASSERT_TRUE(keyframes->write((*good)->msg).ok());
  ASSERT_TRUE(keyframes->write((*good)->msg).ok());
  dds_wait_for_acks(clouds->handle(), DDS_SECS(5));
  dds_wait_for_acks(imu->handle(), DDS_SECS(5));
  dds_wait_for_acks(keyframes->handle(), DDS_SECS(5));
  std::this_thread::sleep_for(500ms);

  const std::string odom_log = stop(odometry);
  const std::string map_log = stop(map);
  EXPECT_NE(odom_log.find("bad 1 clouds, 1 imu; out of order 0 clouds, 1 imu; duplicate 0 clouds, 1 imu"), std::string::npos) << odom_log;
  EXPECT_NE(odom_log.find("point_step"), std::string::npos) << odom_log;
  EXPECT_NE(map_log.find("1 keyframes from 1 robot(s)"), std::string::npos) << map_log;
  EXPECT_NE(map_log.find("1 duplicates, 1 of unknown robots"), std::string::npos) << map_log;
}

}  // namespace
}  // namespace slict::test
