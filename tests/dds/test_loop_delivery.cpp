// The loop server's own acknowledgements: slict_play -> slict_odometry (keeping each keyframe until both the
// map server and the loop server acknowledged it, delivery.acknowledged_by = both) -> slict_map_server and
// slict_loop_server, each on a keyframe store. The loop server is held stopped (SIGSTOP: alive, deaf and
// silent; its DDS lease runs out) for 25 s while keyframes are made, killed and restarted on its store once, or
// SIGKILLed at 20 random moments (seeded) and restarted on its store each time, while the odometry and the map
// server go on. After every kill each keyframe the loop server had acknowledged is in its store. Afterwards its
// store holds every keyframe the odometry made (0 lost), in the order they were made; the corrections it
// published are those of a loop server that never stopped (an in-process loop component fed the same keyframes,
// the map server's store, one at a time in id order: loop_runs.hpp), and the pose graph a loop server restores
// from its store is that one's. Each test starts and stops its own processes (bounded waits; Child kills what
// is left).
#include <algorithm>
#include <random>

#include "loop_runs.hpp"
#include "store_wait.hpp"
#include "slict/mapping/keyframe_store.hpp"

namespace slict::test {
namespace {

/// A store's keyframes in the order they were stored, and its correction id base (0 when it has none).
struct StoreRead {
  std::vector<Keyframe> keyframes;
  uint64_t id_base = 0;
};
StoreRead read_store(const std::string& path) {
  StoreRead out;
  auto c = mapping::read_keyframe_store(path);
  EXPECT_TRUE(c.ok()) << (c.ok() ? "" : c.error().to_string());
  if (!c.ok()) return out;
  EXPECT_TRUE(c->problems.empty()) << c->problems.front();
  for (const auto& k : c->keyframes) out.keyframes.push_back(k.keyframe);
  const auto base = c->meta.find("correction_id_base");
  if (base != c->meta.end()) out.id_base = static_cast<uint64_t>(base->second);
  return out;
}

std::vector<uint64_t> ids_of(const std::vector<Keyframe>& keyframes) {
  std::vector<uint64_t> ids;
  for (const Keyframe& k : keyframes) ids.push_back(k.id);
  return ids;
}

/// The live loop server's corrections (ids from `live_base`) against the reference's (ids from `ref_base`):
/// the newest the same, and every one the listener heard the same, poses within 1 um. The listener may have
/// missed some: a loop server frozen past its lease, or killed soon after a restart, may have published
/// corrections before the listener found its writer again (they are lost to it, or die with the server), and a
/// restarted one publishes again only the newest it restored. Each correction carries the whole state, so the
/// newest is what every receiver ends with.
void expect_same_corrections(const std::map<uint64_t, Correction>& live, uint64_t live_base,
                             const std::map<uint64_t, Correction>& ref, uint64_t ref_base) {
  std::map<uint64_t, const Correction*> a, b;
  for (const auto& [id, c] : live) a[id - live_base] = &c;
  for (const auto& [id, c] : ref) b[id - ref_base] = &c;
  ASSERT_FALSE(b.empty());
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.rbegin()->first, b.rbegin()->first) << "the newest correction published live is not the reference's";
  for (const auto& [seq, l] : a) ASSERT_EQ(b.count(seq), 1u) << "correction " << seq << " published live, not by the reference";
  for (const auto& [seq, r] : b) {
    if (a.count(seq) == 0) continue;
    const Correction& l = *a.at(seq);
    ASSERT_EQ(l.poses.size(), r->poses.size()) << "correction " << seq;
    for (size_t i = 0; i < r->poses.size(); ++i) {
      EXPECT_EQ(l.poses[i].id, r->poses[i].id) << "correction " << seq;
      EXPECT_LT((l.poses[i].T_world_body.p - r->poses[i].T_world_body.p).norm(), 1e-6) << "correction " << seq;
    }
    EXPECT_LT((l.T_world_epoch.p - r->T_world_epoch.p).norm(), 1e-6) << "correction " << seq;
    EXPECT_EQ(l.epoch, r->epoch) << "correction " << seq;
  }
}

enum class Outage { kFrozen, kRestarted, kKilledRandomly };
constexpr int kRandomKills = 20;

/// The pose graph (robot 0) a loop server restores from `store`: a component made on it, on its own domain.
std::vector<std::pair<uint64_t, Pose>> restored_graph(uint32_t domain, const std::string& store) {
  dds::ParticipantOptions po;
  po.domain = domain;
  po.name = "test_loop_restore";
  auto participant = dds::Participant::create(po);
  EXPECT_TRUE(participant.ok());
  if (!participant.ok()) return {};
  auto executor = dds::Executor::create(*participant);
  EXPECT_TRUE(executor.ok());
  if (!executor.ok()) return {};
  app::SystemOptions options;
  EXPECT_TRUE(load_options_from_file(config_path("sim.yaml"), options).ok());
  loop::LoopComponentOptions lo;
  lo.loop = options.loop;
  lo.store_path = store;
  auto component = loop::LoopComponent::create(*participant, **executor, lo);
  EXPECT_TRUE(component.ok()) << component.error().to_string();
  if (!component.ok()) return {};
  const auto poses = (*component)->poses();
  const auto robot0 = poses.find(0);
  return robot0 == poses.end() ? std::vector<std::pair<uint64_t, Pose>>{} : robot0->second;
}

/// One run with the loop server away for `away` mid-run; every check of the header comment.
void run_with_loop_outage(uint32_t domain, uint32_t reference_domain, const std::string& tag, Outage outage,
                          std::chrono::seconds away) {
  const fs::path dir = tmp_dir(tag);
  const Sequence seq = simulate(block_loop_scenario(dir), 40.0, dir);
  const std::string map_store = (dir / "map.db").string(), loop_store = (dir / "loop.db").string();
  Listener listener(domain);
  Child odometry(node_argv(SLICT_ODOMETRY_BIN, domain, {},
                           {"--sensor-qos", "playback", "--set", "delivery.keep_until_acknowledged=true", "--set",
                            "delivery.acknowledged_by=both", "--set", "delivery.resend_interval=1"}),
                 (dir / "odometry.log").string());
  Child map(node_argv(SLICT_MAP_SERVER_BIN, domain, {}, {"--store", map_store, "--snapshot-period", "0"}),
            (dir / "map.log").string());
  // delivery.gap_wait (10 s) is the loop server's own wall-clock bound on a missing id: in a sanitizer build,
  // where the odometry's re-sends come several times slower, it scales with the tests' bounds (time_scale()).
  const std::string gap_wait = "delivery.gap_wait=" + std::to_string(10.0 * time_scale());
  auto loop_server = [&](int run) {
    return Child(node_argv(SLICT_LOOP_SERVER_BIN, domain, {}, {"--store", loop_store, "--set", gap_wait}),
                 (dir / ("loop_" + std::to_string(run) + ".log")).string());
  };
  Child loop = loop_server(0);
  // The data comes at 1/time_scale() of real time, and the waits and the outage stretch by time_scale(): an
  // odometry several times slower (a sanitizer build) then keeps up with the data as the normal build does at 1x,
  // and the outage spans as much data.
  Child play({SLICT_PLAY_BIN, seq.bag, "--domain", std::to_string(domain), "--rate", std::to_string(1.0 / time_scale()),
              "--wait-for-subscribers", "1", "--quiet"},
             (dir / "play.log").string());
  const auto loop_acked = [&] { return listener.acked_ids(dds::Acknowledger::kLoopServer); };
  ASSERT_TRUE(Listener::wait_until([&] { return loop_acked().size() >= 3; }, scaled(120s))) << odometry.log() << loop.log();

  const size_t made_before = listener.keyframe_ids().size();
  if (outage == Outage::kFrozen) {
    loop.signal(SIGSTOP);
    const size_t acked_before = loop_acked().size();
    std::this_thread::sleep_for(scaled(away));
    EXPECT_EQ(loop_acked().size(), acked_before) << "the stopped loop server acknowledged";
    loop.signal(SIGCONT);
  } else if (outage == Outage::kKilledRandomly) {
    // Each trial kills the server at a random moment (seeded) after it acknowledged a keyframe it had not
    // before (or, once the playback ended, everything is acknowledged): while keyframes go into its store and
    // its pose graph. Not "everything is acknowledged" alone: while the robot stands still at the start no
    // keyframe comes, and the kills would all fall there.
    std::mt19937 rng(20261225);
    std::uniform_int_distribution<int> pause_ms(0, 800);
    size_t checked = 0;
    for (int kill = 1; kill <= kRandomKills; ++kill) {
      const size_t before = loop_acked().size();
      Listener::wait_until([&] {
        return loop_acked().size() > before || (!play.running() && loop_acked() == listener.keyframe_ids());
      }, scaled(30s));
      std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms(rng)));
      loop.signal(SIGKILL);
      ASSERT_TRUE(loop.wait(5s).has_value()) << "the killed loop server did not exit";
      // Everything acknowledged until now was committed by the processes that are gone.
      const std::set<uint64_t> acked = loop_acked();
      const std::vector<uint64_t> stored = ids_of(read_store(loop_store).keyframes);
      const std::set<uint64_t> in_store(stored.begin(), stored.end());
      for (uint64_t id : acked) EXPECT_TRUE(in_store.count(id)) << "acknowledged keyframe " << id << " is not in the store";
      checked += acked.size();
      loop = loop_server(kill);
    }
    std::printf("%d kills; %zu acknowledgements checked against the loop store after the kills\n", kRandomKills,
                checked);
  } else {
    loop.signal(SIGKILL);
    ASSERT_TRUE(loop.wait(5s).has_value()) << "the killed loop server did not exit";
    std::this_thread::sleep_for(scaled(away));
    loop = loop_server(1);
  }
  const size_t made_meanwhile = listener.keyframe_ids().size() - made_before;
  ASSERT_EQ(play.wait(scaled(180s)).value_or(-1), 0) << play.log();

  // The odometry stops re-sending once both servers acknowledged every keyframe: no keyframe for 4 s (four
  // re-send intervals) after the playback. Its summary then says whether any still waits. The listener's own
  // view of the servers' acknowledgements may miss one sent while it and a thawed or restarted server had not
  // found each other again (volatile), which the odometry, had it missed it too, would have had re-sent: so
  // the wait is on the map server's store.
  ASSERT_TRUE(Listener::wait_until([&] { return stored_all_made(map_store, listener); }, scaled(180s)))
      << listener.keyframe_ids().size() << " keyframes made, not all in the map server's store\n" << odometry.log();
  listener.wait_settled(4s, scaled(240s));
  std::this_thread::sleep_for(2s);
  const std::string odometry_log = stop(odometry, 12000ms);
  const std::string loop_log = stop(loop, 5000ms);
  // The map server's reader may still hold copies: every restart of the loop server is a new reader, and each
  // one got every waiting keyframe, the map server too (2116 such copies in a 20-kill run); it acknowledges
  // each again on its way out, which took 8.9 s on a loaded machine.
  stop(map, scaled(20000ms));
  const std::string what = outage == Outage::kFrozen      ? "stopped for " + std::to_string(away.count()) + " s"
                           : outage == Outage::kRestarted ? "killed and restarted after " + std::to_string(away.count()) + " s"
                                                          : "killed " + std::to_string(kRandomKills) + " times";
  std::printf("loop server %s: %zu keyframes made meanwhile\n%s\n%s\n", what.c_str(), made_meanwhile, summary_of(odometry_log, "odometry (robot 0):").c_str(),
              summary_of(loop_log, "loop server:").c_str());
  EXPECT_GT(made_meanwhile, 10u);
  EXPECT_EQ(summary_number(odometry_log, "odometry (robot 0):", "lost"), 0) << odometry_log;
  EXPECT_EQ(summary_number(odometry_log, "odometry (robot 0):", "unacknowledged"), 0) << odometry_log;
  EXPECT_GT(summary_number(odometry_log, "odometry (robot 0):", "re-sent"), 0) << odometry_log;
  // A restarted server is a new reader: what waits goes to it at once (odometry/node/src/resend_policy.hpp).
  if (outage != Outage::kFrozen) {
    EXPECT_GT(summary_number(odometry_log, "odometry (robot 0):", "to a new reader"), 0) << odometry_log;
  }
  const long made_by_odometry = summary_number(odometry_log, "odometry (robot 0):", "keyframes");
  EXPECT_EQ(summary_number(odometry_log, "odometry (robot 0):", "by the loop server"), made_by_odometry);
  EXPECT_EQ(summary_number(odometry_log, "odometry (robot 0):", "by the map server"), made_by_odometry);
  std::printf("the listener heard %zu of the loop server's acknowledgements\n", loop_acked().size());
  EXPECT_EQ(summary_number(loop_log, "loop server:", "late"), 0) << loop_log;
  EXPECT_EQ(summary_number(loop_log, "loop server:", "ids given up"), 0) << loop_log;
  const long made = made_by_odometry;

  // The loop server's store: every keyframe, once, in the order the odometry made them.
  const StoreRead live = read_store(loop_store);
  const std::vector<uint64_t> live_ids = ids_of(live.keyframes);
  EXPECT_EQ(static_cast<long>(live_ids.size()), made) << "keyframes made by the odometry vs in the loop store";
  EXPECT_TRUE(std::is_sorted(live_ids.begin(), live_ids.end())) << "the pose graph took keyframes out of order";
  EXPECT_EQ(std::set<uint64_t>(live_ids.begin(), live_ids.end()), listener.keyframe_ids());

  // The reference: the keyframes as the map server stored them, in id order, through a loop server that never
  // stopped.
  StoreRead from_map = read_store(map_store);
  std::sort(from_map.keyframes.begin(), from_map.keyframes.end(),
            [](const Keyframe& a, const Keyframe& b) { return a.id < b.id; });
  ASSERT_EQ(ids_of(from_map.keyframes), live_ids);
  LoopRun reference;
  run_loop(reference_domain, from_map.keyframes, (dir / "reference.db").string(), 0, reference);
  if (::testing::Test::HasFatalFailure()) return;
  const auto live_corrections = listener.corrections();
  std::printf("%zu corrections published live, %zu by the loop server that never stopped\n", live_corrections.size(),
              reference.corrections.size());
  ASSERT_GE(reference.corrections.size(), 1u) << "the sequence must close a loop";
  // A frozen server's lease runs out too: it comes back as a new reader and writer, and the listener once heard 39
  // of its 40 corrections.
  expect_same_corrections(live_corrections, live.id_base, reference.corrections, 5000);

  // The pose graph a loop server restores from the live store is the one that never stopped had.
  const auto graph = restored_graph(reference_domain, loop_store);
  ASSERT_EQ(graph.size(), reference.graph.size());
  double worst = 0;
  for (size_t i = 0; i < graph.size(); ++i) {
    EXPECT_EQ(graph[i].first, reference.graph[i].first) << "graph pose " << i;
    worst = std::max(worst, (graph[i].second.p - reference.graph[i].second.p).norm());
  }
  EXPECT_LT(worst, 1e-6) << "largest position difference of the restored pose graph";
  std::printf("pose graph restored from the loop store: %zu poses, largest position difference %.3g m\n",
              graph.size(), worst);
}

TEST(DdsLoopDelivery, LoopServerStoppedFor25sEndsAsOneThatNeverStopped) {
  run_with_loop_outage(test_domain(28), test_domain(29), "loop_frozen", Outage::kFrozen, 25s);
}

TEST(DdsLoopDelivery, LoopServerKilledAndRestartedOnItsStoreEndsAsOneThatNeverStopped) {
  run_with_loop_outage(test_domain(30), test_domain(48), "loop_killed", Outage::kRestarted, 10s);
}

TEST(DdsLoopDelivery, LoopServerKilled20TimesAtRandomLosesNoAcknowledgedKeyframe) {
  run_with_loop_outage(test_domain(19), test_domain(20), "loop_killed_randomly", Outage::kKilledRandomly, 0s);
}

}  // namespace
}  // namespace slict::test
