// Crash recovery of the distributed system: slict_play -> slict_odometry (keeping keyframes until they are
// acknowledged) -> slict_map_server (with a keyframe store) + slict_loop_server, the map server SIGKILLed at
// random moments (seeded) and restarted on the same store while the run goes on. After every kill each
// keyframe the map server had acknowledged is in the store; at the end no keyframe is lost (the store holds
// every keyframe the odometry made, and the odometry reports none unacknowledged or dropped), and the map the
// live server holds equals the map rebuilt from the store (node for node; N exact, S and C within 1e-9 of
// their scale). A loop server restarted on its store rebuilds the pose graph of one that never stopped: the
// same corrections (ids and poses) after the restart. A map server held stopped for 30 s gets every keyframe
// afterwards. A server refuses a store that is not one, and leaves the file alone. A map server that keeps at most
// 2 keyframe clouds in memory (the others read back from its store when corrections move them) holds the same
// map as one that keeps them all, and never more than 2 clouds. Each test starts and stops
// its own processes (bounded waits; Child kills what is left).
#include <unistd.h>

#include <random>

#include "loop_runs.hpp"
#include "node_fixture.hpp"
#include "store_wait.hpp"
#include "slict/app/system_options.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/loop/loop_component.hpp"
#include "slict/mapping/map_server_component.hpp"
#include "slict/mapping/keyframe_store.hpp"
#include "slict/mapping/map_file.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace slict::test {
namespace {

std::set<uint64_t> stored_ids(const std::string& store) {
  auto c = mapping::read_keyframe_store(store);
  EXPECT_TRUE(c.ok()) << (c.ok() ? "" : c.error().to_string());
  std::set<uint64_t> ids;
  if (!c.ok()) return ids;
  EXPECT_TRUE(c->problems.empty()) << c->problems.front();
  for (const auto& k : c->keyframes) ids.insert(k.keyframe.id);
  return ids;
}

/// The map a fresh server rebuilds from the store: every keyframe at its stored world pose.
mapping::SurfelMap rebuild(const std::string& store, const mapping::SurfelMapOptions& options) {
  auto map = mapping::SurfelMap::create(options);
  EXPECT_TRUE(map.ok());
  auto c = mapping::read_keyframe_store(store);
  EXPECT_TRUE(c.ok());
  for (const auto& k : c->keyframes) {
    Keyframe kf = k.keyframe;
    kf.id = (uint64_t{kf.robot_id} << 40) | kf.id;
    kf.T_world_body = k.T_world_body;
    EXPECT_TRUE(map->insert_keyframe(kf).ok());
  }
  return std::move(*map);
}

/// Asks the map server on the participant's domain to export `formats` into `folder` (made here); the error
/// (empty: exported).
std::string export_map(const dds::Participant& participant, const fs::path& folder, const char* formats) {
  fs::create_directories(folder);
  using ExportClient = dds::ServiceClient<dds::ExportMapRequestDds, dds::ExportMapResponseDds>;
  auto client = ExportClient::create(participant, "/slict/export_map");
  if (!client.ok()) return client.error().to_string();
  if (!(*client)->wait_for_service(Duration::seconds(30))) return "no export service within 30 s";
  const std::string dir = folder.string();
  dds::ExportMapRequestDds req{};
  req.directory = const_cast<char*>(dir.c_str());
  req.formats = const_cast<char*>(formats);
  bool exported = false;
  std::string message;
  const Status called = (*client)->call(req, [&](const dds::ExportMapResponseDds& r) {
    exported = r.success;
    message = r.message ? r.message : "";
  }, Duration::seconds(60));
  if (!called.ok()) return called.error().to_string();
  return exported ? "" : "export failed: " + message;
}

/// Node for node: the same nodes, N exact, S within 1e-9 of max(|S|, N h) and C within 1e-9 of max(|C|, N h^2)
/// (h: the node's edge). Returns the number of nodes compared.
size_t expect_same_map(const mapping::SurfelMap& live, const mapping::SurfelMap& rebuilt, double leaf) {
  size_t nodes = 0, bad = 0;
  double worst = 0;
  live.for_each_node([&](const mapping::NodeView& a) {
    ++nodes;
    const auto b = rebuilt.find_node(a.key);
    if (!b || b->moments.n != a.moments.n) {
      ++bad;
      return;
    }
    const double h = leaf * std::ldexp(1.0, a.key.depth);
    const double ds = (a.moments.s + a.moments.n * (a.centre - b->centre) - b->moments.s).norm() /
                      std::max(a.moments.s.norm(), a.moments.n * h);
    const double dc = (a.moments.c - b->moments.c).norm() / std::max(a.moments.c.norm(), a.moments.n * h * h);
    worst = std::max({worst, ds, dc});
  });
  size_t rebuilt_nodes = 0;
  rebuilt.for_each_node([&](const mapping::NodeView&) { ++rebuilt_nodes; });
  EXPECT_EQ(bad, 0u) << "nodes missing from the rebuilt map or with another N";
  EXPECT_EQ(rebuilt_nodes, nodes);
  EXPECT_LT(worst, 1e-9) << "largest relative moment difference";
  std::printf("live map vs map rebuilt from the store: %zu nodes, largest relative moment difference %.3g\n", nodes,
              worst);
  return nodes;
}

TEST(DdsPersist, KilledMapServerLosesNoAcknowledgedKeyframe) {
  constexpr uint32_t kDomain = test_domain(5);
  constexpr int kKills = 20;
  const fs::path dir = tmp_dir("persist_kill");
  const Sequence seq = simulate("urban_loop", 30.0, dir);
  const std::string store = (dir / "map.db").string();
  const std::vector<std::string> delivery{"--set", "delivery.keep_until_acknowledged=true", "--set",
                                          "delivery.resend_interval=0.5"};
  auto map_server = [&](int run) {
    return Child(node_argv(SLICT_MAP_SERVER_BIN, kDomain, {}, {"--store", store, "--snapshot-period", "0"}),
                 (dir / ("map_" + std::to_string(run) + ".log")).string());
  };

  Listener listener(kDomain);
  std::vector<std::string> odometry_args{"--sensor-qos", "playback"};
  odometry_args.insert(odometry_args.end(), delivery.begin(), delivery.end());
  Child odometry(node_argv(SLICT_ODOMETRY_BIN, kDomain, {}, odometry_args), (dir / "odometry.log").string());
  Child loop(node_argv(SLICT_LOOP_SERVER_BIN, kDomain, {}), (dir / "loop.log").string());
  Child map = map_server(0);
  Child play({SLICT_PLAY_BIN, seq.bag, "--domain", std::to_string(kDomain), "--rate", "1", "--wait-for-subscribers",
              "1", "--quiet"},
             (dir / "play.log").string());
  // The kills start once keyframes flow (the first acknowledgement).
  ASSERT_TRUE(Listener::wait_until([&] { return !listener.acked_ids().empty(); }, 120s)) << odometry.log() << map.log();

  // Each trial kills the server at a random moment (seeded) after it acknowledged a keyframe it had not
  // before (or, once the playback ended, everything is acknowledged), i.e. while keyframes are being stored.
  std::mt19937 rng(20261224);
  std::uniform_int_distribution<int> pause_ms(0, 800);
  size_t checked = 0;
  for (int kill = 1; kill <= kKills; ++kill) {
    const size_t before = listener.acked_ids().size();
    Listener::wait_until([&] {
      return listener.acked_ids().size() > before || (!play.running() && listener.acked_ids() == listener.keyframe_ids());
    }, 30s);
    std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms(rng)));
    map.signal(SIGKILL);
    ASSERT_TRUE(map.wait(5s).has_value()) << "the killed map server did not exit";
    // Everything acknowledged until now was committed by the processes that are gone.
    const std::set<uint64_t> acked = listener.acked_ids();
    const std::set<uint64_t> in_store = stored_ids(store);
    for (uint64_t id : acked) EXPECT_TRUE(in_store.count(id)) << "acknowledged keyframe " << id << " is not in the store";
    EXPECT_GE(in_store.size(), acked.size());
    checked += acked.size();
    map = map_server(kill);
  }
  std::printf("%d kills; %zu acknowledgements checked against the store after the kills\n", kKills, checked);
  ASSERT_EQ(play.wait(180s).value_or(-1), 0) << play.log();

  // The run finishes: the odometry's backlog drains into the last map server.
  // The odometry first works off what it holds (a sanitizer build falls minutes behind the playback), so that
  // the store is compared with every keyframe it made and its stop has nothing left to process.
  listener.wait_settled(4s, scaled(240s));
  ASSERT_TRUE(Listener::wait_until([&] { return stored_all_made(store, listener); }, scaled(120s)))
      << stored_ids(store).size() << " of " << listener.keyframe_ids().size() << " keyframes stored\n" << odometry.log();
  const std::string odometry_log = stop(odometry, 12000ms);
  EXPECT_EQ(summary_number(odometry_log, "odometry (robot 0):", "lost"), 0) << odometry_log;
  EXPECT_EQ(summary_number(odometry_log, "odometry (robot 0):", "unacknowledged"), 0) << odometry_log;
  const long made = summary_number(odometry_log, "odometry (robot 0):", "keyframes");
  EXPECT_GT(summary_number(odometry_log, "odometry (robot 0):", "re-sent"), 0) << odometry_log;

  // No correction may change the map between the export and the stop: the loop server stops first, and what
  // it published has arrived (a bounded pause) before the export.
  stop(loop, 5000ms);
  std::this_thread::sleep_for(2s);
  // The live server's map, then its stop; then the map a restart would build from the store.
  const fs::path exported = dir / "export";
  const std::string export_error = export_map(listener.participant(), exported, "native");
  ASSERT_TRUE(export_error.empty()) << export_error;
  const std::string map_log = stop(map, 5000ms);
  EXPECT_GT(summary_number(map_log, "map server:", "rebuilt from the store"), 0) << map_log;

  const std::set<uint64_t> in_store = stored_ids(store);
  EXPECT_EQ(static_cast<long>(in_store.size()), made) << "keyframes made by the odometry vs stored";
  EXPECT_EQ(in_store, listener.keyframe_ids());

  app::SystemOptions options;
  ASSERT_TRUE(load_options_from_file(config_path("sim.yaml"), options).ok());
  auto live = mapping::load_map((exported / "map.slictmap").string());
  ASSERT_TRUE(live.ok()) << live.error().to_string();
  EXPECT_GT(expect_same_map(*live, rebuild(store, options.map), options.map.leaf_size), 1000u);
}

TEST(DdsPersist, MapServerUnreachableFor30sLosesNothing) {
  constexpr uint32_t kDomain = test_domain(8);
  const fs::path dir = tmp_dir("persist_outage");
  const Sequence seq = simulate("urban_loop", 40.0, dir);
  const std::string store = (dir / "map.db").string();
  Listener listener(kDomain);
  Child odometry(node_argv(SLICT_ODOMETRY_BIN, kDomain, {},
                           {"--sensor-qos", "playback", "--set", "delivery.keep_until_acknowledged=true", "--set",
                            "delivery.resend_interval=1"}),
                 (dir / "odometry.log").string());
  Child map(node_argv(SLICT_MAP_SERVER_BIN, kDomain, {}, {"--store", store, "--snapshot-period", "0"}),
            (dir / "map.log").string());
  Child play({SLICT_PLAY_BIN, seq.bag, "--domain", std::to_string(kDomain), "--rate", "1", "--wait-for-subscribers",
              "1", "--quiet"},
             (dir / "play.log").string());
  ASSERT_TRUE(Listener::wait_until([&] { return !listener.acked_ids().empty(); }, 120s)) << odometry.log() << map.log();
  // The map server stops answering for 30 s (SIGSTOP: alive, but deaf and silent; its DDS lease runs out).
  map.signal(SIGSTOP);
  const size_t acked_before = listener.acked_ids().size();
  std::this_thread::sleep_for(30s);
  const size_t made_meanwhile = listener.keyframe_ids().size() - acked_before;
  EXPECT_EQ(listener.acked_ids().size(), acked_before) << "acknowledged while stopped";
  map.signal(SIGCONT);
  ASSERT_EQ(play.wait(180s).value_or(-1), 0) << play.log();
  // The odometry first works off what it holds (a sanitizer build falls minutes behind the playback), so that
  // the store is compared with every keyframe it made and its stop has nothing left to process.
  listener.wait_settled(4s, scaled(240s));
  ASSERT_TRUE(Listener::wait_until([&] { return stored_all_made(store, listener); }, scaled(120s)))
      << stored_ids(store).size() << " of " << listener.keyframe_ids().size() << " keyframes stored\n" << odometry.log();
  const std::string odometry_log = stop(odometry, 12000ms);
  const std::string map_log = stop(map, 5000ms);
  std::printf("outage: %zu keyframes made while the map server was stopped\n%s\n", made_meanwhile,
              odometry_log.substr(odometry_log.find("odometry (robot 0):")).c_str());
  EXPECT_GT(made_meanwhile, 10u);
  EXPECT_EQ(summary_number(odometry_log, "odometry (robot 0):", "lost"), 0) << odometry_log;
  EXPECT_EQ(summary_number(odometry_log, "odometry (robot 0):", "unacknowledged"), 0) << odometry_log;
  EXPECT_GT(summary_number(odometry_log, "odometry (robot 0):", "re-sent"), 0) << odometry_log;
  // Counted: the backlog reached at least what was made during the outage.
  EXPECT_GE(summary_number(odometry_log, "odometry (robot 0):", "waiting"), static_cast<long>(made_meanwhile)) << odometry_log;
  const std::set<uint64_t> in_store = stored_ids(store);
  EXPECT_EQ(static_cast<long>(in_store.size()), summary_number(odometry_log, "odometry (robot 0):", "keyframes"));
  EXPECT_EQ(in_store, listener.keyframe_ids());
  EXPECT_EQ(summary_number(map_log, "map server:", "bad keyframes"), 0) << map_log;
}

TEST(DdsPersist, ServersRefuseAStoreThatIsNotOneAndLeaveItAlone) {
  constexpr uint32_t kDomain = test_domain(9);
  const fs::path dir = tmp_dir("persist_refuse");
  const fs::path foreign = dir / "notes.db";
  std::ofstream(foreign) << "not a keyframe store\n";
  for (const char* bin : {SLICT_MAP_SERVER_BIN, SLICT_LOOP_SERVER_BIN}) {
    Child server(node_argv(bin, kDomain, {}, {"--store", foreign.string()}), (dir / "server.log").string());
    const auto rc = server.wait(30s);
    ASSERT_TRUE(rc.has_value()) << bin << " did not exit";
    EXPECT_NE(*rc, 0) << server.log();
    EXPECT_NE(server.log().find(foreign.string() + ": not a slict keyframe store"), std::string::npos) << server.log();
    std::ifstream in(foreign);
    std::string text;
    std::getline(in, text);
    EXPECT_EQ(text, "not a keyframe store");
  }
}

/// The same corrections (ids, poses) and pose graph from both runs.
void expect_same_corrections(const LoopRun& got, const LoopRun& want, double tol) {
  ASSERT_EQ(got.corrections.size(), want.corrections.size());
  for (const auto& [id, c] : want.corrections) {
    ASSERT_EQ(got.corrections.count(id), 1u) << "correction " << id;
    const Correction& r = got.corrections.at(id);
    ASSERT_EQ(r.poses.size(), c.poses.size());
    for (size_t i = 0; i < c.poses.size(); ++i) {
      EXPECT_LT((r.poses[i].T_world_body.p - c.poses[i].T_world_body.p).norm(), tol) << "correction " << id;
    }
    EXPECT_LT((r.T_world_epoch.p - c.T_world_epoch.p).norm(), tol);
  }
  ASSERT_EQ(got.graph.size(), want.graph.size());
  for (size_t i = 0; i < want.graph.size(); ++i) {
    EXPECT_LT((got.graph[i].second.p - want.graph[i].second.p).norm(), tol) << "graph pose " << i;
  }
}

TEST(DdsPersist, RestartedLoopServerKeepsItsPoseGraph) {
  constexpr uint32_t kDomainA = test_domain(6), kDomainB = test_domain(7);
  const fs::path dir = tmp_dir("persist_loop");
  const Sequence seq = simulate(block_loop_scenario(dir), 40.0, dir);
  run_offline(seq, dir / "offline", {"--no-loop"});  // the odometry's keyframes, as they went on the wire
  auto stored = mapping::read_keyframe_store((dir / "offline" / "keyframes.db").string());
  ASSERT_TRUE(stored.ok()) << stored.error().to_string();
  std::vector<Keyframe> keyframes;
  for (const auto& k : stored->keyframes) keyframes.push_back(k.keyframe);
  ASSERT_GT(keyframes.size(), 40u);
  const size_t restart_at = keyframes.size() * 3 / 5;

  LoopRun once, restarted;
  run_loop(kDomainA, keyframes, (dir / "loop_once.db").string(), 0, once);
  run_loop(kDomainB, keyframes, (dir / "loop_restarted.db").string(), restart_at, restarted);
  if (HasFatalFailure()) return;
  EXPECT_EQ(restarted.restored, restart_at);
  size_t after_restart = 0;
  for (const auto& [id, c] : once.corrections) after_restart += c.poses.size() > restart_at ? 1u : 0u;
  std::printf("loop server: %zu keyframes, restart after %zu; %zu corrections (%zu after the restart)\n",
              keyframes.size(), restart_at, once.corrections.size(), after_restart);
  ASSERT_GE(after_restart, 1u) << "the sequence must close a loop after the restart";
  // The same corrections, ids included: the restarted server took its id base and pose graph from the store.
  expect_same_corrections(restarted, once, 1e-6);
}

TEST(DdsPersist, LoopServerWithThreeKeyframesInMemoryMakesTheSameCorrections) {
  // Registration targets made again from the store's clouds are the points that were dropped: the same loops,
  // the same corrections, while at most 3 keyframes' points are in memory.
  constexpr uint32_t kDomainA = test_domain(15), kDomainB = test_domain(16);
  constexpr size_t kInMemory = 3;
  const fs::path dir = tmp_dir("persist_loop_points");
  const Sequence seq = simulate(block_loop_scenario(dir), 40.0, dir);
  run_offline(seq, dir / "offline", {"--no-loop"});
  auto stored = mapping::read_keyframe_store((dir / "offline" / "keyframes.db").string());
  ASSERT_TRUE(stored.ok()) << stored.error().to_string();
  std::vector<Keyframe> keyframes;
  for (const auto& k : stored->keyframes) keyframes.push_back(k.keyframe);
  LoopRun every, few;
  run_loop(kDomainA, keyframes, (dir / "loop_all.db").string(), 0, every, 0);
  run_loop(kDomainB, keyframes, (dir / "loop_few.db").string(), 0, few, kInMemory);
  if (HasFatalFailure()) return;
  std::printf("loop server: %zu keyframes, %zu corrections; at most %zu keyframes' points in memory with the bound "
              "(%zu without), %llu made again from the store\n", keyframes.size(), every.corrections.size(),
              few.most_points_in_memory, every.most_points_in_memory,
              static_cast<unsigned long long>(few.points_made_again));
  ASSERT_GE(every.corrections.size(), 1u) << "the sequence must close a loop";
  EXPECT_LE(few.most_points_in_memory, kInMemory);
  EXPECT_EQ(every.most_points_in_memory, keyframes.size());
  EXPECT_GT(few.points_made_again, 0u);
  EXPECT_EQ(every.points_made_again, 0u);
  expect_same_corrections(few, every, 1e-12);
}

Result<std::shared_ptr<dds::Participant>> participant_on(uint32_t domain, const std::string& name) {
  dds::ParticipantOptions po;
  po.domain = domain;
  po.name = name;
  return dds::Participant::create(po);
}

/// Keyframes on the walls and floor of a 12 m x 8 m room along a path, and corrections that move all of them.
std::vector<Keyframe> room_keyframes(size_t n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<Keyframe> out;
  for (size_t i = 0; i < n; ++i) {
    Keyframe kf;
    kf.id = i;
    kf.stamp = Time::from_ns(static_cast<int64_t>(1 + i) * 500'000'000);
    kf.T_world_body.p = {0.2 * static_cast<double>(i), 0.05 * static_cast<double>(i % 3), 0};
    kf.T_world_body.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.02 * static_cast<double>(i), Eigen::Vector3d::UnitZ()));
    auto cloud = std::make_shared<PointCloud>();
    cloud->stamp = kf.stamp;
    cloud->frame_id = "body";
    for (int k = 0; k < 3000; ++k) {
      Eigen::Vector3d w;
      const double a = u(rng), b = u(rng);
      switch (k % 3) {
        case 0: w = {12 * a - 2, 8 * b - 4, -1.5 + noise(rng)}; break;  // floor
        case 1: w = {10 + noise(rng), 8 * a - 4, 3 * b - 1.5}; break;   // wall ahead
        default: w = {12 * a - 2, 4 + noise(rng), 3 * b - 1.5}; break;  // wall on the left
      }
      const Eigen::Vector3d body = kf.T_world_body.inverse() * w;
      Point p;
      p.x = static_cast<float>(body.x());
      p.y = static_cast<float>(body.y());
      p.z = static_cast<float>(body.z());
      p.intensity = static_cast<float>(k % 100);
      p.dt_ns = k * 1000;
      cloud->points.push_back(p);
    }
    kf.cloud_body = std::move(cloud);
    out.push_back(std::move(kf));
  }
  return out;
}

TEST(DdsPersist, AStoppedLoopServerTakesWhatItsReaderStillHolds) {
  // The executor never runs: the keyframes wait in the component's reader, as the last ones do when a stop
  // signal comes while the server is busy. finish() takes them: stored and acknowledged, none lost.
  constexpr uint32_t kDomain = test_domain(17);
  constexpr size_t kKeyframes = 5;
  const fs::path dir = tmp_dir("persist_loop_finish");
  std::mt19937 rng(17);
  const std::vector<Keyframe> keyframes = room_keyframes(kKeyframes, rng);
  auto participant = participant_on(kDomain, "test_loop_finish");
  ASSERT_TRUE(participant.ok()) << participant.error().to_string();
  app::SystemOptions options;
  ASSERT_TRUE(load_options_from_file(config_path("sim.yaml"), options).ok());
  auto executor = dds::Executor::create(*participant);
  ASSERT_TRUE(executor.ok());
  loop::LoopComponentOptions lo;
  lo.loop = options.loop;
  lo.store_path = (dir / "loop.db").string();
  auto component = loop::LoopComponent::create(*participant, **executor, lo);
  ASSERT_TRUE(component.ok()) << component.error().to_string();
  auto writer = dds::Writer<dds::KeyframeDds>::create(**participant, "rt/slict/keyframes", dds::QosProfile::kKeyframes);
  auto witness = dds::Reader<dds::KeyframeDds>::create(**participant, "rt/slict/keyframes", dds::QosProfile::kKeyframes);
  ASSERT_TRUE(writer.ok() && witness.ok());
  ASSERT_TRUE(writer->wait_for_readers(2, Duration::seconds(30)));
  for (const Keyframe& k : keyframes) {
    auto view = dds::KeyframeView::create(k, "odom");
    ASSERT_TRUE(view.ok());
    ASSERT_TRUE(writer->write((*view)->msg).ok());
  }
  // Delivered: the second reader of the same participant has them all.
  size_t seen = 0;
  ASSERT_TRUE(Listener::wait_until([&] {
    witness->take([&](const dds::KeyframeDds&) { ++seen; });
    return seen == kKeyframes;
  }, 30s)) << seen;
  EXPECT_EQ((*component)->stats().keyframes, 0u);
  (*component)->finish();
  const loop::LoopComponentStats st = (*component)->stats();
  EXPECT_EQ(st.keyframes, kKeyframes) << (*component)->summary();
  EXPECT_EQ(st.acks, kKeyframes);
  EXPECT_EQ(st.store_errors, 0u);
  component->reset();
  auto stored = mapping::read_keyframe_store((dir / "loop.db").string());
  ASSERT_TRUE(stored.ok()) << stored.error().to_string();
  EXPECT_EQ(stored->keyframes.size(), kKeyframes);
}

TEST(DdsPersist, MapServerWithTwoCloudsInMemoryHoldsTheMapOfOneWithAll) {
  constexpr uint32_t kDomain = test_domain(14);
  constexpr size_t kKeyframes = 40, kCacheSize = 2;
  const fs::path dir = tmp_dir("persist_cloud_cache");
  std::mt19937 rng(1224);
  const std::vector<Keyframe> keyframes = room_keyframes(kKeyframes, rng);
  auto participant = participant_on(kDomain, "cloud_cache_test");
  ASSERT_TRUE(participant.ok());
  auto executor = dds::Executor::create(*participant);
  ASSERT_TRUE(executor.ok());
  app::SystemOptions options;
  ASSERT_TRUE(load_options_from_file(config_path("sim.yaml"), options).ok());
  auto server = [&](const std::string& store, size_t cache) {
    mapping::MapServerOptions mo;
    mo.map = options.map;
    mo.snapshot_period = Duration::seconds(0);
    mo.store_path = (dir / store).string();
    mo.cached_clouds = cache;
    auto c = mapping::MapServerComponent::create(*participant, **executor, mo);
    EXPECT_TRUE(c.ok()) << c.error().to_string();
    return c.ok() ? std::move(*c) : nullptr;
  };
  auto small = server("small.db", kCacheSize);
  auto full = server("full.db", 0);
  ASSERT_TRUE(small && full);
  auto keyframe_writer = dds::Writer<dds::KeyframeDds>::create(**participant, "rt/slict/keyframes", dds::QosProfile::kKeyframes);
  auto correction_writer = dds::Writer<dds::CorrectionDds>::create(**participant, "rt/slict/corrected_poses",
                                                                   dds::QosProfile::kCorrections);
  ASSERT_TRUE(keyframe_writer.ok() && correction_writer.ok());
  ASSERT_TRUE((*executor)->start().ok());
  ASSERT_TRUE(keyframe_writer->wait_for_readers(2, Duration::seconds(30)));
  ASSERT_TRUE(correction_writer->wait_for_readers(2, Duration::seconds(30)));

  uint64_t most_in_memory = 0, corrections = 0;
  auto both = [&](const std::function<bool(const mapping::MapServerStats&)>& done) {
    return Listener::wait_until([&] {
      const auto a = small->stats(), b = full->stats();
      most_in_memory = std::max(most_in_memory, a.clouds_in_memory);
      return done(a) && done(b);
    }, 60s);
  };
  std::normal_distribution<double> shift(0, 0.05);
  for (size_t i = 0; i < kKeyframes; ++i) {
    auto view = dds::KeyframeView::create(keyframes[i], "odom");
    ASSERT_TRUE(view.ok());
    ASSERT_TRUE(keyframe_writer->write((*view)->msg).ok());
    ASSERT_TRUE(both([&](const auto& s) { return s.stored == i + 1; })) << small->summary() << "\n" << full->summary();
    if (i % 8 != 7) continue;
    // A correction moving every keyframe so far (a loop closed): most of them are no longer in the small cache.
    Correction c;
    c.sequence = ++corrections;
    c.T_world_epoch.p = {shift(rng), shift(rng), 0};
    for (size_t k = 0; k <= i; ++k) {
      Pose T = keyframes[k].T_world_body;
      T.p += Eigen::Vector3d(shift(rng), shift(rng), 0.2 * shift(rng));
      T.q = (T.q * Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * shift(rng), Eigen::Vector3d::UnitZ()))).normalized();
      c.poses.push_back({keyframes[k].id, T});
    }
    const dds::CorrectionView cv(c, keyframes[i].stamp, "map");
    ASSERT_TRUE(correction_writer->write(cv.msg).ok());
    ASSERT_TRUE(both([&](const auto& s) { return s.corrections_applied == corrections; }))
        << small->summary() << "\n" << full->summary();
  }
  (*executor)->stop();
  const mapping::MapServerStats a = small->stats(), b = full->stats();
  std::printf("%s\n%s\n", small->summary().c_str(), full->summary().c_str());
  EXPECT_EQ(a.corrections_bad + b.corrections_bad + a.store_errors + b.store_errors, 0u) << a.last_error << b.last_error;
  EXPECT_EQ(a.keyframes_moved, b.keyframes_moved);
  EXPECT_GE(a.keyframes_moved, 3 * kKeyframes);
  EXPECT_LE(most_in_memory, kCacheSize);
  EXPECT_LE(a.clouds_in_memory_peak, kCacheSize);
  EXPECT_GE(a.clouds_read, a.keyframes_moved - kCacheSize * corrections);  // all but the cached ones read back
  EXPECT_EQ(b.clouds_in_memory, kKeyframes);
  EXPECT_EQ(b.clouds_read, 0u);
  EXPECT_GT(expect_same_map(small->map(), full->map(), options.map.leaf_size), 1000u);
  // The poses and (read back from the store) the clouds of every keyframe are those of the server with all.
  const auto ka = small->keyframes(0, true), kb = full->keyframes(0);
  ASSERT_EQ(ka.size(), kb.size());
  for (size_t k = 0; k < ka.size(); ++k) {
    EXPECT_EQ(ka[k].T_world_body.p, kb[k].T_world_body.p);
    ASSERT_TRUE(ka[k].cloud_body && kb[k].cloud_body);
    ASSERT_EQ(ka[k].cloud_body->size(), kb[k].cloud_body->size());
    EXPECT_EQ(ka[k].cloud_body->points.back().x, kb[k].cloud_body->points.back().x);
  }
  // Restarted on its store, it rebuilds the same map with at most 2 clouds in memory.
  small.reset();
  auto executor2 = dds::Executor::create(*participant);
  ASSERT_TRUE(executor2.ok());
  mapping::MapServerOptions mo;
  mo.map = options.map;
  mo.snapshot_period = Duration::seconds(0);
  mo.store_path = (dir / "small.db").string();
  mo.cached_clouds = kCacheSize;
  auto restarted = mapping::MapServerComponent::create(*participant, **executor2, mo);
  ASSERT_TRUE(restarted.ok()) << restarted.error().to_string();
  EXPECT_EQ((*restarted)->stats().restored, kKeyframes);
  EXPECT_LE((*restarted)->stats().clouds_in_memory_peak, kCacheSize);
  EXPECT_GT(expect_same_map((*restarted)->map(), full->map(), options.map.leaf_size), 1000u);
  // Its export (native map and points) reads the released clouds back for the while, then releases them again.
  ASSERT_TRUE((*executor2)->start().ok());
  const fs::path exported = dir / "export";
  const std::string export_error = export_map(**participant, exported, "native,ply_points");
  (*executor2)->stop();
  ASSERT_TRUE(export_error.empty()) << export_error;
  EXPECT_EQ((*restarted)->stats().clouds_in_memory, kCacheSize);
  EXPECT_EQ((*restarted)->stats().clouds_read, kKeyframes - kCacheSize);
  auto saved = mapping::load_map((exported / "map.slictmap").string());
  ASSERT_TRUE(saved.ok()) << saved.error().to_string();
  EXPECT_EQ(saved->keyframe_ids().size(), kKeyframes);
  EXPECT_GT(expect_same_map(*saved, full->map(), options.map.leaf_size), 1000u);
}

}  // namespace
}  // namespace slict::test
