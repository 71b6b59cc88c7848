// A Fast DDS program as a ROS 2 node: slict_fastdds_peer (Fast DDS 2.9, types from fastddsgen) publishes a
// simulated bag into slict_odometry, receives its nav_msgs/Odometry and calls the map server's
// /slict/get_map_stats with rmw_cyclonedds' request header. The odometry it receives must be the odometry
// slict's own (Cyclone) subscriber receives and slict_offline's on the same bag, pose for pose within 1 mm;
// each reply must echo its request's guid and sequence number and agree with slict's own client.
// Own domain, own processes, bounded waits; the Child destructors kill whatever is left.
#include <unistd.h>

#include "../dds/node_fixture.hpp"

namespace slict::test {
namespace {

struct Call {
  std::map<std::string, std::string> v;
  long long num(const std::string& k) const {
    auto it = v.find(k);
    return it == v.end() ? -1 : std::stoll(it->second);
  }
  unsigned long long unum(const std::string& k) const {
    auto it = v.find(k);
    return it == v.end() ? 0 : std::stoull(it->second);
  }
};

/// The peer's --calls-out lines: "key=value ... message=<rest of the line>".
std::vector<Call> read_calls(const fs::path& path) {
  std::vector<Call> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    Call c;
    const size_t m = line.find("message=");
    if (m != std::string::npos) c.v["message"] = line.substr(m + 8);
    std::istringstream fields(line.substr(0, m));
    std::string kv;
    while (fields >> kv) {
      const size_t eq = kv.find('=');
      if (eq != std::string::npos) c.v[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    out.push_back(c);
  }
  return out;
}

/// The largest position difference of two trajectories that must have the same stamps and rotations.
double largest_difference(const std::vector<StampedPose>& a, const std::vector<StampedPose>& b, const char* what) {
  EXPECT_EQ(a.size(), b.size()) << what;
  double worst = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    EXPECT_EQ(a[i].stamp.ns(), b[i].stamp.ns()) << what << " pose " << i;
    EXPECT_LT(a[i].pose.q.angularDistance(b[i].pose.q), 1e-4) << what << " pose " << i;
    worst = std::max(worst, (a[i].pose.p - b[i].pose.p).norm());
  }
  return worst;
}

uint64_t slict_client_keyframes(const dds::Participant& p) {
  using Client = dds::ServiceClient<dds::GetMapStatsRequestDds, dds::GetMapStatsResponseDds>;
  auto client = Client::create(p, "/slict/get_map_stats");
  EXPECT_TRUE(client.ok());
  if (!client.ok() || !(*client)->wait_for_service(Duration::seconds(10))) return 0;
  dds::GetMapStatsRequestDds req{};
  req.robot_id = 0xFFFFFFFFu;
  uint64_t keyframes = 0;
  EXPECT_TRUE(
      (*client)
          ->call(
              req, [&](const dds::GetMapStatsResponseDds& r) { keyframes = r.keyframes; }, Duration::seconds(10))
          .ok());
  return keyframes;
}

/// SIGINT and a clean exit within 15 s; returns the log. (How fast the components stop is tests/dds' business.)
std::string finish(Child& c) {
  c.signal(SIGINT);
  EXPECT_EQ(c.wait(15s).value_or(-1), 0) << c.log_path() << "\n" << c.log();
  return c.log();
}

std::vector<std::string> peer_argv(const Sequence& seq, uint32_t domain, const fs::path& dir, double rate) {
  return {SLICT_FASTDDS_PEER_BIN,
          seq.bag,
          "--domain",
          std::to_string(domain),
          "--rate",
          std::to_string(rate),
          "--odometry-out",
          (dir / "peer.tum").string(),
          "--calls-out",
          (dir / "calls.txt").string(),
          "--quiet",
          "3",
          // No message before the odometry has matched the peer's writers (fastdds_peer.cpp announce_writers):
          // 1 s of heartbeats alone lost the first scan once with other tests running beside it.
          "--start-file",
          (dir / "odometry_matched").string(),
          "--timeout",
          "400"};
}

/// Makes the peer's --start-file once slict_odometry reports a publisher on each of its sensor topics (the
/// peer's writers, matched on the Cyclone side); false if that does not happen within 60 s.
bool start_when_matched(Child& odometry, Child& peer, const fs::path& dir) {
  const bool matched = Listener::wait_until(
      [&] {
        const std::string log = odometry.log();
        return (log.find("rt/lidar0/points has 1 publisher\n") != std::string::npos &&
                log.find("rt/imu/data has 1 publisher\n") != std::string::npos) ||
               !peer.running();
      },
      60s);
  std::ofstream(dir / "odometry_matched") << "matched\n";
  return matched && peer.running();
}

bool wait_for_calls(Child& peer) {
  return Listener::wait_until(
      [&] { return peer.log().find("map queries answered") != std::string::npos || !peer.running(); }, 300s);
}

TEST(FastDdsPeer, FeedsTheOdometryAndCallsTheMapServerAsARos2NodeWould) {
  constexpr uint32_t kDomain = slict::test::test_domain(39);
  const fs::path dir = tmp_dir("interop_fastdds");
  const Sequence seq = simulate("urban_loop", 12.0, dir);
  run_offline(seq, dir / "offline", {"--no-loop"});
  const auto reference = read_tum(dir / "offline" / "odometry.tum");
  ASSERT_GT(reference.size(), 80u);

  Listener listener(kDomain);
  Child map(node_argv(SLICT_MAP_SERVER_BIN, kDomain, dir / "map"), (dir / "map.log").string());
  Child odometry(node_argv(SLICT_ODOMETRY_BIN, kDomain, dir / "odometry", {"--sensor-qos", "playback"}),
                 (dir / "odometry.log").string());
  Child peer(peer_argv(seq, kDomain, dir, 2.0), (dir / "peer.log").string());
  ASSERT_TRUE(start_when_matched(odometry, peer, dir)) << odometry.log() << peer.log();
  ASSERT_TRUE(wait_for_calls(peer)) << peer.log();
  ASSERT_TRUE(peer.running()) << peer.log();
  // slict's own client, asked right after the peer (nothing is made meanwhile: the odometry waits for data).
  const uint64_t slict_keyframes = slict_client_keyframes(listener.participant());
  // The last scan waits in the odometry for data after it: stopping it publishes the rest.
  const std::string odometry_log = finish(odometry);
  Listener::wait_until([&] { return listener.odometry_count() >= reference.size(); }, 5s);
  std::this_thread::sleep_for(1s);  // the same samples reach the peer
  peer.signal(SIGINT);
  ASSERT_EQ(peer.wait(20s).value_or(-1), 0) << peer.log();
  finish(map);

  const auto received = read_tum(dir / "peer.tum");
  const double vs_listener = largest_difference(received, listener.poses(), "Fast DDS peer vs slict's subscriber");
  const double vs_offline = largest_difference(received, reference, "Fast DDS peer vs slict_offline");
  std::printf(
      "Fast DDS peer: %zu odometry poses; largest position difference %.3g m to slict's subscriber, %.3g m to "
      "slict_offline\n",
      received.size(), vs_listener, vs_offline);
  EXPECT_LT(vs_listener, 1e-3);
  EXPECT_LT(vs_offline, 1e-3);

  const std::vector<Call> calls = read_calls(dir / "calls.txt");
  ASSERT_EQ(calls.size(), 2u) << peer.log();
  for (const Call& c : calls) {
    EXPECT_EQ(c.num("replied"), 1) << c.v.at("request_sequence");
    EXPECT_EQ(c.unum("reply_guid"), c.unum("request_guid"));
    EXPECT_EQ(c.num("reply_sequence"), c.num("request_sequence"));
  }
  EXPECT_NE(calls[0].num("request_sequence"), calls[1].num("request_sequence"));
  EXPECT_NE(calls[0].unum("request_guid"), 0u);
  EXPECT_EQ(calls[0].num("success"), 1) << calls[0].v.at("message");
  EXPECT_GT(calls[0].unum("keyframes"), 0u);
  EXPECT_EQ(calls[0].unum("keyframes"), slict_keyframes);
  EXPECT_EQ(calls[0].num("robots"), 1);
  EXPECT_GT(calls[0].num("depths"), 0);
  EXPECT_EQ(calls[1].num("success"), 0);
  EXPECT_EQ(calls[1].v.at("message"), "robot 4000000000 has no keyframes here");
  std::printf("Fast DDS peer: get_map_stats replies echo guid %llu with sequences %lld and %lld; %llu keyframes\n",
              calls[0].unum("request_guid"), calls[0].num("request_sequence"), calls[1].num("request_sequence"),
              calls[0].unum("keyframes"));
  EXPECT_NE(odometry_log.find("odometry (robot 0):"), std::string::npos) << odometry_log;
}

TEST(FastDdsPeer, ABadBagIsNamed) {
  const fs::path dir = tmp_dir("interop_fastdds_bad_bag");
  std::ofstream(dir / "not_a_bag.bag") << "plain text, no bag";
  for (const fs::path& bag : {dir / "missing.bag", dir / "not_a_bag.bag"}) {
    Child peer({SLICT_FASTDDS_PEER_BIN, bag.string(), "--domain", std::to_string(slict::test::test_domain(41)),
                "--odometry-out", (dir / "peer.tum").string(), "--calls-out", (dir / "calls.txt").string()},
               (dir / "peer.log").string());
    EXPECT_EQ(peer.wait(20s).value_or(-1), 1) << bag;
    EXPECT_EQ(peer.log().rfind("slict_fastdds_peer: ", 0), 0u) << peer.log();
    EXPECT_NE(peer.log().find(bag.string()), std::string::npos) << peer.log();
  }
}

/// Lines `tcpdump -r pcap filter` prints (one per packet).
long count_packets(const fs::path& pcap, const std::string& filter) {
  const fs::path out = pcap.string() + ".txt";
  const std::string cmd = std::string(SLICT_TCPDUMP_BIN) + " -n -r '" + pcap.string() + "' '" + filter + "' > '" +
                          out.string() + "' 2>/dev/null";
  if (std::system(cmd.c_str()) != 0) return -1;
  std::ifstream in(out);
  long n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

// A capture of every UDP datagram sent to the test domain's ports (7400 + 250 d .. + 249, on any interface,
// multicast included) while the Fast DDS peer talks to slict_odometry and the map server: all of them go from
// 127.0.0.1 to 127.0.0.1, and some are Fast DDS's own (RTPS header with vendor id 1.15, eProsima). Needs root
// and tcpdump: says so and skips otherwise.
TEST(FastDdsPeer, StaysOnLoopback) {
  if (std::string(SLICT_TCPDUMP_BIN).empty()) GTEST_SKIP() << "tcpdump not found (scripts/setup.sh installs it)";
  if (geteuid() != 0) GTEST_SKIP() << "not root: cannot capture packets";
  constexpr uint32_t kDomain = slict::test::test_domain(40);
  const fs::path dir = tmp_dir("interop_fastdds_loopback");
  const Sequence seq = simulate("urban_loop", 4.0, dir);
  const int first_port = 7400 + 250 * static_cast<int>(kDomain);
  const fs::path pcap = dir / "capture.pcap";
  Child capture({SLICT_TCPDUMP_BIN, "-i", "any", "-n", "-U", "-w", pcap.string(),
                 "udp dst portrange " + std::to_string(first_port) + "-" + std::to_string(first_port + 249)},
                (dir / "tcpdump.log").string());
  ASSERT_TRUE(Listener::wait_until([&] { return capture.log().find("listening on") != std::string::npos; }, 10s))
      << capture.log();

  Child map(node_argv(SLICT_MAP_SERVER_BIN, kDomain, dir / "map"), (dir / "map.log").string());
  Child odometry(node_argv(SLICT_ODOMETRY_BIN, kDomain, dir / "odometry", {"--sensor-qos", "playback"}),
                 (dir / "odometry.log").string());
  Child peer(peer_argv(seq, kDomain, dir, 4.0), (dir / "peer.log").string());
  ASSERT_TRUE(start_when_matched(odometry, peer, dir)) << odometry.log() << peer.log();
  ASSERT_TRUE(wait_for_calls(peer)) << peer.log();
  finish(odometry);
  peer.signal(SIGINT);
  EXPECT_EQ(peer.wait(20s).value_or(-1), 0) << peer.log();
  finish(map);
  capture.signal(SIGINT);
  ASSERT_TRUE(capture.wait(10s).has_value()) << capture.log();
  ASSERT_EQ(read_calls(dir / "calls.txt").size(), 2u) << peer.log();

  const long all = count_packets(pcap, "udp");
  const long elsewhere = count_packets(pcap, "not (src host 127.0.0.1 and dst host 127.0.0.1)");
  const long fastdds = count_packets(pcap, "udp[8:4] = 0x52545053 and udp[14:2] = 0x010f");
  std::printf("capture on domain %u: %ld datagrams, %ld from Fast DDS, %ld not 127.0.0.1 -> 127.0.0.1\n", kDomain, all,
              fastdds, elsewhere);
  EXPECT_GT(all, 0);
  EXPECT_GT(fastdds, 100);
  EXPECT_EQ(elsewhere, 0);
}

}  // namespace
}  // namespace slict::test
