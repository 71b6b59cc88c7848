// Several robots on one map over DDS on loopback: two simulated robots in one world (slict_sim --robots 2),
// each played by its own slict_play into its own slict_odometry (robot ids 0 and 1, sensor topics under
// /robot1 for the second), one slict_map_server and one slict_loop_server for both, and this test's process
// querying the map while the robots run. Robot 0 is the anchor (its odometry frame is the map frame); robot 1 is
// relocalised into it by the loop server, its keyframes wait in the map server until then, and loops within and
// between the robots correct both trajectories.
#include <unistd.h>

#include "live_queries.hpp"
#include "slict/cli/json.hpp"
#include "slict/interfaces/lie.hpp"

namespace slict::test {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

/// The ground-truth pose at `t`, interpolated between the two samples around it (200 Hz); nothing outside.
std::optional<Pose> gt_at(const std::vector<StampedPose>& gt, Time t) {
  auto it = std::lower_bound(gt.begin(), gt.end(), t, [](const StampedPose& p, Time v) { return p.stamp < v; });
  if (it == gt.end() || it == gt.begin()) return std::nullopt;
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  const double s = static_cast<double>((t - a.stamp).ns()) / static_cast<double>((b.stamp - a.stamp).ns());
  return lie::interpolate(a.pose, b.pose, s);
}

std::vector<std::string> play_argv(const std::string& bag, uint32_t domain, const std::string& ns) {
  std::vector<std::string> a{SLICT_PLAY_BIN, bag, "--domain", std::to_string(domain), "--rate", "1",
                             "--wait-for-subscribers", "1", "--quiet"};
  if (!ns.empty()) a.insert(a.end(), {"--namespace", ns});
  return a;
}

/// Every accepted loop and relocalisation edge of the loop server's report against the ground truth of the two
/// keyframes it joins (both robots' ground truth is in one world frame).
struct EdgeCheck {
  size_t loops = 0, inter_robot_loops = 0, relocalizations = 0, false_edges = 0;
  double worst_translation = 0, worst_rotation_deg = 0;
};

EdgeCheck check_edges(const cli::Json& report, const std::vector<std::vector<StampedPose>>& gt) {
  EdgeCheck out;
  for (const cli::Json& e : report.at("loop_edges")) {
    const auto from = e.at("from_robot").get<uint32_t>(), to = e.at("to_robot").get<uint32_t>();
    const auto T_gt_from = gt_at(gt.at(from), Time::from_ns(e.at("from_stamp_ns").get<int64_t>()));
    const auto T_gt_to = gt_at(gt.at(to), Time::from_ns(e.at("to_stamp_ns").get<int64_t>()));
    EXPECT_TRUE(T_gt_from && T_gt_to) << e.dump();
    if (!T_gt_from || !T_gt_to) continue;
    const auto& v = e.at("T_from_to");
    const Pose measured(Eigen::Quaterniond(v[6].get<double>(), v[3].get<double>(), v[4].get<double>(), v[5].get<double>()),
                        Eigen::Vector3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>()));
    const Pose error = (T_gt_from->inverse() * *T_gt_to).inverse() * measured;
    const double dt = error.p.norm(), dr = lie::log_quat(error.q).norm() * kRadToDeg;
    out.worst_translation = std::max(out.worst_translation, dt);
    out.worst_rotation_deg = std::max(out.worst_rotation_deg, dr);
    // A false loop registers two different places: metres off. A true one is off by the ICP's error.
    const bool is_false = dt > 0.3 || dr > 1.5;
    out.false_edges += is_false ? 1 : 0;
    EXPECT_FALSE(is_false) << "edge " << e.dump() << ": " << dt << " m, " << dr << " deg from the ground truth";
    if (e.at("kind") == "relocalization") {
      ++out.relocalizations;
    } else {
      ++out.loops;
      if (from != to) ++out.inter_robot_loops;
    }
  }
  return out;
}

/// ATE of both robots' final keyframe poses in the shared map frame: one SE(3) alignment for the fleet, found
/// on the anchor (robot 0: its odometry frame is the map frame), applied unchanged to robot 1.
std::pair<double, double> fleet_ate(const std::vector<StampedPose>& est0, const std::vector<StampedPose>& est1,
                                    const std::vector<std::vector<StampedPose>>& gt) {
  auto anchor = eval::evaluate(est0, gt[0], eval::EvalOptions{});
  EXPECT_TRUE(anchor.ok()) << (anchor.ok() ? "" : anchor.error().to_string());
  if (!anchor.ok()) return {1e9, 1e9};
  std::vector<StampedPose> moved;
  for (const StampedPose& p : est1) moved.push_back({p.stamp, anchor->alignment.S_ref_est.apply(p.pose)});
  eval::EvalOptions none;
  none.align = eval::AlignMode::kNone;
  auto second = eval::evaluate(moved, gt[1], none);
  EXPECT_TRUE(second.ok()) << (second.ok() ? "" : second.error().to_string());
  if (!second.ok()) return {anchor->ate.translation_m.rmse, 1e9};
  return {anchor->ate.translation_m.rmse, second->ate.translation_m.rmse};
}

TEST(DdsFleet, TwoRobotsShareOneMapAndLoopsBetweenThemCorrectBoth) {
  constexpr uint32_t kDomain = slict::test::test_domain(27);
  const fs::path dir = process_tmp_dir("fleet");
  const fs::path dumps = dir / "states";
  fs::create_directories(dumps);
  const std::string sim = std::string(SLICT_SIM_BIN) + " --quiet --robots 2 --duration 20 --out " + (dir / "sim").string();
  ASSERT_EQ(std::system(sim.c_str()), 0) << sim;
  std::vector<std::vector<StampedPose>> gt;
  for (int r = 0; r < 2; ++r) gt.push_back(read_tum(dir / "sim" / ("robot" + std::to_string(r)) / "sequence.gt.tum"));

  Listener listener(kDomain);
  const std::vector<std::string> robots{"--robots", "0,1"};
  Child map(node_argv(SLICT_MAP_SERVER_BIN, kDomain, dir / "map",
                      {"--robots", "0,1", "--snapshot-period", "0", "--dump-queried-maps", dumps.string()}),
            (dir / "map.log").string());
  Child loop(node_argv(SLICT_LOOP_SERVER_BIN, kDomain, dir / "loop", robots), (dir / "loop.log").string());
  Child odometry0(node_argv(SLICT_ODOMETRY_BIN, kDomain, {}, {"--robot-id", "0", "--sensor-qos", "playback"}),
                  (dir / "odometry0.log").string());
  Child odometry1(node_argv(SLICT_ODOMETRY_BIN, kDomain, {},
                            {"--robot-id", "1", "--sensor-namespace", "/robot1", "--sensor-qos", "playback"}),
                  (dir / "odometry1.log").string());
  const dds::Participant& p = listener.participant();
  auto probe = dds::Writer<dds::KeyframeDds>::create(p, "rt/slict/keyframes", dds::QosProfile::kKeyframes);
  ASSERT_TRUE(probe.ok());
  ASSERT_TRUE(probe->wait_for_readers(3, Duration::seconds(30)));  // the map server, the loop server, the listener
  auto q = QueryClient::create(p, "/slict/query_surfels");
  auto a = AssociateClient::create(p, "/slict/associate");
  ASSERT_TRUE(q.ok() && a.ok());
  ASSERT_TRUE((*q)->wait_for_service(Duration::seconds(30)) && (*a)->wait_for_service(Duration::seconds(30)));

  Child play0(play_argv((dir / "sim" / "robot0" / "sequence.bag").string(), kDomain, ""), (dir / "play0.log").string());
  Child play1(play_argv((dir / "sim" / "robot1" / "sequence.bag").string(), kDomain, "/robot1"),
              (dir / "play1.log").string());
  // The map while both robots run (the playback, and the odometries' keyframes still coming when they lag
  // behind it): every answer is checked below against the state it was taken from.
  size_t last_count = 0;
  auto last_change = std::chrono::steady_clock::now();
  const auto robots_running = [&] {
    const size_t n = listener.keyframe_count();
    if (n != last_count) {
      last_count = n;
      last_change = std::chrono::steady_clock::now();
    }
    return play0.running() || play1.running() || std::chrono::steady_clock::now() - last_change < 3s;
  };
  const LiveQueries live = query_while(**q, **a, robots_running, 240s);
  ASSERT_EQ(play0.wait(120s).value_or(-1), 0) << play0.log();
  ASSERT_EQ(play1.wait(120s).value_or(-1), 0) << play1.log();
  // The odometries may lag behind the playback: their stops process what they buffered and publish the last
  // keyframes; then the servers catch up (the loop server last: it registers and relocalises).
  listener.wait_settled(3s, 180s);
  const std::string odo_logs = stop(odometry0, 60000ms) + stop(odometry1, 60000ms);
  listener.wait_map_server_caught_up(20s, 400s);
  const std::string loop_log = stop(loop, 60000ms);
  listener.wait_map_server_caught_up(3s, 60s);
  const std::string map_log = stop(map, 30000ms);  // it writes both robots' outputs and the map exports

  // Robot 1 was relocalised, every keyframe of both robots is in the map.
  const long made = summary_number(odo_logs, "odometry (robot 0):", "keyframes") +
                    summary_number(odo_logs, "odometry (robot 1):", "keyframes");
  EXPECT_EQ(summary_number(map_log, "map server:", "keyframes"), made) << map_log;
  EXPECT_NE(map_log.find("robot 1 in the map frame"), std::string::npos) << map_log;
  EXPECT_NE(loop_log.find("robot 1 localised"), std::string::npos) << loop_log;
  EXPECT_GE(summary_number(loop_log, "loop server:", "relocalisations"), 1) << loop_log;

  // Every accepted loop and the relocalisation against the ground truth: none is false, and at least one loop
  // joins the two robots.
  std::ifstream report_file(dir / "loop" / "loop_report.json");
  ASSERT_TRUE(report_file.good());
  const cli::Json report = cli::Json::parse(report_file);
  const EdgeCheck edges = check_edges(report, gt);
  std::printf("%zu loops (%zu between the robots), %zu relocalisations; %zu false; worst %.3f m, %.3f deg\n",
              edges.loops, edges.inter_robot_loops, edges.relocalizations, edges.false_edges, edges.worst_translation,
              edges.worst_rotation_deg);
  EXPECT_EQ(edges.relocalizations, 1u);
  EXPECT_GE(edges.inter_robot_loops, 1u);
  EXPECT_EQ(edges.false_edges, 0u);

  // Both trajectories in the shared frame, with one alignment for the fleet.
  const auto [ate0, ate1] = fleet_ate(read_tum(dir / "map" / "keyframes.tum"),
                                      read_tum(dir / "map" / "keyframes_robot1.tum"), gt);
  std::printf("shared-frame keyframe ATE: robot 0 %.4f m, robot 1 %.4f m (robot 0's alignment)\n", ate0, ate1);
  EXPECT_LE(ate0, 0.05);
  EXPECT_LE(ate1, 0.05);

  // The map while the robots ran.
  const LiveQueryCounts counts = check_live_queries(live, dumps);
  EXPECT_GE(live.taken.size(), 10u);
  EXPECT_GE(counts.versions, 5u);
  EXPECT_GT(counts.surfels, 1000u);
  EXPECT_NE(map_log.find("(0 bad)"), std::string::npos) << map_log;
}

}  // namespace
}  // namespace slict::test
