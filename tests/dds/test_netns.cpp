// Several machines, emulated: two network namespaces joined by a veth pair, the odometry (and slict_play) in
// one, the map and loop servers in the other, with a DDS configuration naming the veth interfaces and peers
// (no multicast). The result must be the run's on loopback. Needs root to make namespaces: says so and skips
// otherwise. The namespaces are this test's own (named after its pid) and are removed at the end; traffic
// goes only over the veth pair. A second run cuts the link for 30 s (the map server's side of the veth pair
// down: unreachable, as a network outage makes it) while keyframes are made: the run ends with every keyframe
// in the map server's store, none lost, the outage's backlog re-sent.
#include <unistd.h>

#include "node_fixture.hpp"
#include "slict/mapping/keyframe_store.hpp"

namespace slict::test {
namespace {

int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

class NetnsPair {
 public:
  NetnsPair() {
    const std::string id = std::to_string(getpid());
    a_ = "slict_a_" + id;
    b_ = "slict_b_" + id;
    if (geteuid() != 0) {
      why_ = "not root";
      return;
    }
    const std::string va = "sla" + id, vb = "slb" + id;  // veth names are at most 15 characters
    ok_ = sh("ip netns add " + a_) == 0 && sh("ip netns add " + b_) == 0 &&
          sh("ip link add " + va + " type veth peer name " + vb) == 0 && sh("ip link set " + va + " netns " + a_) == 0 &&
          sh("ip link set " + vb + " netns " + b_) == 0 &&
          sh("ip -n " + a_ + " addr add 10.231.0.1/24 dev " + va) == 0 &&
          sh("ip -n " + b_ + " addr add 10.231.0.2/24 dev " + vb) == 0 && sh("ip -n " + a_ + " link set " + va + " up") == 0 &&
          sh("ip -n " + b_ + " link set " + vb + " up") == 0 && sh("ip -n " + a_ + " link set lo up") == 0 &&
          sh("ip -n " + b_ + " link set lo up") == 0;
    if (!ok_) why_ = "cannot make network namespaces here (ip netns add / veth failed)";
    veth_a_ = va;
    veth_b_ = vb;
  }
  ~NetnsPair() {
    sh("ip netns del " + a_);
    sh("ip netns del " + b_);
  }
  bool ok() const { return ok_; }
  const std::string& why() const { return why_; }
  const std::string& a() const { return a_; }
  const std::string& b() const { return b_; }
  const std::string& veth_a() const { return veth_a_; }
  const std::string& veth_b() const { return veth_b_; }

 private:
  std::string a_, b_, veth_a_, veth_b_, why_;
  bool ok_ = false;
};

std::string dds_config(const fs::path& path, const std::string& iface, const std::string& self, const std::string& peer) {
  std::ofstream(path) << "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain Id=\"any\"><General><Interfaces>"
                         "<NetworkInterface name=\""
                      << iface
                      << "\"/></Interfaces><AllowMulticast>false</AllowMulticast><MaxMessageSize>65500B</MaxMessageSize>"
                         "</General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20"
                         "</MaxAutoParticipantIndex><Peers><Peer address=\""
                      << peer << "\"/><Peer address=\"" << self << "\"/></Peers></Discovery></Domain></CycloneDDS>\n";
  return path.string();
}

std::vector<std::string> in_ns(const std::string& ns, std::vector<std::string> argv) {
  std::vector<std::string> out{"/usr/sbin/ip", "netns", "exec", ns};
  out.insert(out.end(), argv.begin(), argv.end());
  return out;
}

/// Keyframes in the map server's store so far (0 while it does not exist yet).
size_t index_lines(const fs::path& store) {
  auto n = mapping::stored_keyframe_count(store.string());
  return n.ok() ? static_cast<size_t>(*n) : 0;
}

TEST(DdsNetns, OdometryAndServersOnTwoHostsGiveTheLoopbackResult) {
  NetnsPair net;
  if (!net.ok()) GTEST_SKIP() << "several-machines test skipped: " << net.why();
  constexpr uint32_t kDomain = slict::test::test_domain(26);
  const fs::path dir = tmp_dir("netns");
  const Sequence seq = simulate("urban_loop", 20.0, dir);
  run_offline(seq, dir / "offline", {"--no-loop"});
  const std::string cfg_a = dds_config(dir / "a.xml", net.veth_a(), "10.231.0.1", "10.231.0.2");
  const std::string cfg_b = dds_config(dir / "b.xml", net.veth_b(), "10.231.0.2", "10.231.0.1");
  auto node = [&](const char* bin, const std::string& cfg, const fs::path& out, std::vector<std::string> extra) {
    // loop.enabled false everywhere: the loop server receives every keyframe but closes no loop, so the result
    // is slict_offline --no-loop's exactly.
    extra.insert(extra.begin(), {"--dds-config", cfg, "--set", "loop.enabled=false"});
    return node_argv(bin, kDomain, out, extra);
  };
  Child map(in_ns(net.b(), node(SLICT_MAP_SERVER_BIN, cfg_b, dir / "map", {})), (dir / "map.log").string());
  Child loop(in_ns(net.b(), node(SLICT_LOOP_SERVER_BIN, cfg_b, dir / "loop", {})), (dir / "loop.log").string());
  Child odometry(in_ns(net.a(), node(SLICT_ODOMETRY_BIN, cfg_a, dir / "odometry", {"--sensor-qos", "playback"})),
                 (dir / "odometry.log").string());
  Child play(in_ns(net.a(), {SLICT_PLAY_BIN, seq.bag, "--domain", std::to_string(kDomain), "--dds-config", cfg_a,
                             "--rate", "2", "--wait-for-subscribers", "1", "--quiet"}),
             (dir / "play.log").string());
  ASSERT_EQ(play.wait(180s).value_or(-1), 0) << play.log();
  const auto reference = read_tum(dir / "offline" / "keyframes.tum");
  const fs::path index = dir / "map" / "keyframes.db";
  // The last keyframe comes when the odometry stops (its last scans wait for data after them).
  // On a loaded machine the odometry lags the player: wait while keyframes keep coming (bounded).
  size_t seen = 0;
  auto last_change = std::chrono::steady_clock::now();
  EXPECT_TRUE(Listener::wait_until([&] {
    const size_t n = index_lines(index);
    if (n != seen) {
      seen = n;
      last_change = std::chrono::steady_clock::now();
    }
    return n + 1 >= reference.size() || std::chrono::steady_clock::now() - last_change > 20s;
  }, 300s)) << "the map server did not get the keyframes in time";
  EXPECT_GE(index_lines(index) + 1, reference.size())
      << index_lines(index) << " of " << reference.size() << " keyframes reached the map server\n" << map.log();
  std::this_thread::sleep_for(1s);
  const std::string odom_log = stop(odometry);
  EXPECT_TRUE(Listener::wait_until([&] { return index_lines(index) >= reference.size(); }, 10s)) << map.log();
  const std::string map_log = stop(map);
  const std::string loop_log = stop(loop);
  EXPECT_EQ(summary_number(loop_log, "loop server:", "keyframes"), static_cast<long>(reference.size())) << loop_log;
  // The odometry across the veth pair is slict_offline's (the loopback test shows the same).
  const auto odom = read_tum(dir / "odometry" / "odometry.tum");
  const auto offline_odom = read_tum(dir / "offline" / "odometry.tum");
  ASSERT_EQ(odom.size(), offline_odom.size());
  double worst = 0;
  for (size_t i = 0; i < odom.size(); ++i) worst = std::max(worst, (odom[i].pose.p - offline_odom[i].pose.p).norm());
  EXPECT_LT(worst, 1e-3);
  // Every keyframe crossed to the other host: the map server's keyframes are the offline run's.
  const auto keyframes = read_tum(dir / "map" / "keyframes.tum");
  ASSERT_EQ(keyframes.size(), reference.size()) << map_log;
  double kf_worst = 0;
  for (size_t i = 0; i < keyframes.size(); ++i) {
    EXPECT_EQ(keyframes[i].stamp.ns(), reference[i].stamp.ns());
    kf_worst = std::max(kf_worst, (keyframes[i].pose.p - reference[i].pose.p).norm());
  }
  std::printf("across the veth pair: %zu poses (largest difference %.3g m), %zu keyframes (%.3g m)\n", odom.size(), worst,
              keyframes.size(), kf_worst);
  EXPECT_LT(kf_worst, 1e-3);
}

TEST(DdsNetns, AMapServerCutOffFor30sGetsEveryKeyframeAfterwards) {
  NetnsPair net;
  if (!net.ok()) GTEST_SKIP() << "several-machines test skipped: " << net.why();
  constexpr uint32_t kDomain = slict::test::test_domain(34);
  const fs::path dir = tmp_dir("netns_cut");
  const Sequence seq = simulate("urban_loop", 40.0, dir);
  const std::string cfg_a = dds_config(dir / "a.xml", net.veth_a(), "10.231.0.1", "10.231.0.2");
  const std::string cfg_b = dds_config(dir / "b.xml", net.veth_b(), "10.231.0.2", "10.231.0.1");
  const fs::path store = dir / "map.db";
  Child map(in_ns(net.b(), node_argv(SLICT_MAP_SERVER_BIN, kDomain, {},
                                     {"--dds-config", cfg_b, "--store", store.string(), "--snapshot-period", "0"})),
            (dir / "map.log").string());
  Child odometry(in_ns(net.a(), node_argv(SLICT_ODOMETRY_BIN, kDomain, {},
                                          {"--dds-config", cfg_a, "--sensor-qos", "playback", "--set",
                                           "delivery.resend_interval=1"})),
                 (dir / "odometry.log").string());
  Child play(in_ns(net.a(), {SLICT_PLAY_BIN, seq.bag, "--domain", std::to_string(kDomain), "--dds-config", cfg_a,
                             "--rate", "1", "--wait-for-subscribers", "1", "--quiet"}),
             (dir / "play.log").string());
  ASSERT_TRUE(Listener::wait_until([&] { return index_lines(store) >= 5; }, 120s)) << odometry.log() << map.log();
  // The cut: the map server's end of the link goes down for 30 s (its DDS lease runs out on both sides).
  ASSERT_EQ(sh("ip -n " + net.b() + " link set " + net.veth_b() + " down"), 0);
  const size_t stored_before = index_lines(store);
  std::this_thread::sleep_for(30s);
  const size_t stored_during = index_lines(store) - stored_before;
  ASSERT_EQ(sh("ip -n " + net.b() + " link set " + net.veth_b() + " up"), 0);
  ASSERT_EQ(play.wait(180s).value_or(-1), 0) << play.log();
  // The backlog crosses once the link is back (bounded): the store stops growing.
  size_t seen = 0;
  auto last_change = std::chrono::steady_clock::now();
  Listener::wait_until([&] {
    const size_t n = index_lines(store);
    if (n != seen) {
      seen = n;
      last_change = std::chrono::steady_clock::now();
    }
    return std::chrono::steady_clock::now() - last_change > 8s;
  }, 180s);
  const std::string odometry_log = stop(odometry, 12000ms);
  const std::string map_log = stop(map);
  std::printf("link cut for 30 s: %zu keyframes stored during the cut\n%s\n", stored_during,
              summary_of(odometry_log, "odometry (robot 0):").c_str());
  const long made = summary_number(odometry_log, "odometry (robot 0):", "keyframes");
  EXPECT_LE(stored_during, 2u) << "keyframes crossed a link that was down";
  EXPECT_EQ(summary_number(odometry_log, "odometry (robot 0):", "lost"), 0) << odometry_log;
  EXPECT_EQ(summary_number(odometry_log, "odometry (robot 0):", "unacknowledged"), 0) << odometry_log;
  EXPECT_GT(summary_number(odometry_log, "odometry (robot 0):", "re-sent"), 0) << odometry_log;
  EXPECT_GT(summary_number(odometry_log, "odometry (robot 0):", "waiting"), 10) << "the outage's backlog\n" << odometry_log;
  EXPECT_EQ(static_cast<long>(index_lines(store)), made) << "keyframes made vs stored\n" << map_log;
  EXPECT_EQ(summary_number(map_log, "map server:", "bad keyframes"), 0) << map_log;
}

}  // namespace
}  // namespace slict::test
