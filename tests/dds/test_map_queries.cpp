// The map server's query services over DDS, with slict_map_server in its own process:
// - keyframes written by this test, then every service's answer against the same query in process over a map
//   built here from the same keyframes, and every bad request answered with an error naming it;
// - slict_play + slict_odometry feeding the server while a client queries it: every answer agrees with a
//   brute-force search over the map state it was taken from (the server's test hook saves each state).
#include "live_queries.hpp"

namespace slict::test {
namespace {

/// Keyframes of planes (a floor and two walls) for the server and for the in-process reference.
std::vector<Keyframe> plane_keyframes() {
  std::vector<Keyframe> out;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-6, 6), h(0, 3);
  std::normal_distribution<double> g(0, 0.01);
  for (uint64_t k = 0; k < 3; ++k) {
    auto pc = std::make_shared<PointCloud>();
    for (int i = 0; i < 4000; ++i) {
      const Eigen::Vector3d p[3] = {{u(rng), u(rng), g(rng)}, {6 + g(rng), u(rng), h(rng)}, {u(rng), -6 + g(rng), h(rng)}};
      for (const auto& q : p) pc->points.push_back(Point{float(q.x()), float(q.y()), float(q.z()), 0.f, 0, 0, 0});
    }
    Keyframe kf;
    kf.id = k;
    kf.stamp = Time::from_ns(int64_t(1 + k) * 1000000000);
    pc->stamp = kf.stamp;
    kf.T_world_body.p = Eigen::Vector3d(0.1 * double(k), 0.05 * double(k), 0);
    kf.cloud_body = pc;
    out.push_back(kf);
  }
  return out;
}

TEST(DdsMapQueries, EveryServiceAgreesWithTheInProcessQueryAndBadRequestsGetTheirError) {
  constexpr uint32_t kDomain = slict::test::test_domain(32);
  const fs::path dir = tmp_dir("map_queries_direct");
  Child map(node_argv(SLICT_MAP_SERVER_BIN, kDomain, {}, {"--snapshot-period", "0"}), (dir / "map.log").string());
  Listener listener(kDomain);
  const dds::Participant& p = listener.participant();
  auto keyframes = dds::Writer<dds::KeyframeDds>::create(p, "rt/slict/keyframes", dds::QosProfile::kKeyframes);
  ASSERT_TRUE(keyframes.ok());
  ASSERT_TRUE(keyframes->wait_for_readers(2, Duration::seconds(30)));  // the map server and the listener
  auto reference = mapping::SurfelMap::create(sim_map_options());
  ASSERT_TRUE(reference.ok());
  for (const Keyframe& kf : plane_keyframes()) {
    auto v = dds::KeyframeView::create(kf, "odom");
    ASSERT_TRUE(v.ok()) << v.error().message;
    ASSERT_TRUE(keyframes->write((*v)->msg).ok());
    ASSERT_TRUE(reference->insert_keyframe(kf).ok());
  }
  auto q = QueryClient::create(p, "/slict/query_surfels");
  auto a = AssociateClient::create(p, "/slict/associate");
  auto r = RegionClient::create(p, "/slict/get_region");
  auto st = StatsClient::create(p, "/slict/get_map_stats");
  auto ex = ExportClient::create(p, "/slict/export_map");
  ASSERT_TRUE(q.ok() && a.ok() && r.ok() && st.ok() && ex.ok());
  ASSERT_TRUE((*q)->wait_for_service(Duration::seconds(30)) && (*a)->wait_for_service(Duration::seconds(30)) &&
              (*r)->wait_for_service(Duration::seconds(30)) && (*st)->wait_for_service(Duration::seconds(30)) &&
              (*ex)->wait_for_service(Duration::seconds(30)));
  // Wait until the server holds all three keyframes.
  ASSERT_TRUE(Listener::wait_until([&] {
    return query(**q, box_request({-1, -1, -1}, {1, 1, 1}, -1)).keyframes == 3;
  }, 30s));

  // Good requests: the same answer as in process.
  const dds::QuerySurfelsRequestDds good[] = {box_request({-3, -3, -1}, {3, 3, 1}, -1), box_request({-7, -7, -1}, {7, 7, 4}, 2),
                                              sphere_request({5.5, 0, 1.5}, 2.0, -1), sphere_request({0, -6, 1}, 3, 3)};
  for (const auto& req : good) {
    const SurfelReply got = query(**q, req);
    ASSERT_TRUE(got.success) << got.message;
    EXPECT_EQ(got.version, 3u);
    auto want = mapping::query_surfels(*reference, to_query(req));
    ASSERT_TRUE(want.ok());
    EXPECT_GT(want->size(), 10u);
    expect_surfels_equal(got.surfels, *want, "query");
  }
  std::vector<geometry_msgs_msg_dds__Point_> points;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-5, 5), n(-0.2, 0.2);
  for (int i = 0; i < 500; ++i) points.push_back({u(rng), u(rng), n(rng)});
  for (int i = 0; i < 100; ++i) points.push_back({u(rng), u(rng), 3 + u(rng)});  // off every surface
  const AssociateReply assoc = associate(**a, points);
  ASSERT_TRUE(assoc.success) << assoc.message;
  size_t matched = 0;
  expect_associations_equal(assoc, *reference, points, &matched);
  EXPECT_GT(matched, 400u);

  dds::GetRegionRequestDds region{};
  region.min = {-7, -7, -1};
  region.max = {7, 7, 4};
  region.depth = 2;
  uint32_t region_points = 0;
  std::vector<float> region_xyz;
  ASSERT_TRUE((*r)->call(region, [&](const dds::GetRegionResponseDds& rr) {
    EXPECT_TRUE(rr.success) << rr.message;
    region_points = rr.cloud.width;
    EXPECT_EQ(rr.cloud.point_step, 36u);
    for (uint32_t i = 0; i < rr.cloud.width; ++i) {
      float xyz[3];
      std::memcpy(xyz, rr.cloud.data._buffer + i * 36, 12);
      region_xyz.insert(region_xyz.end(), xyz, xyz + 3);
    }
  }, Duration::seconds(20)).ok());
  auto want_region = mapping::query_surfels(*reference, to_query(good[1]));
  ASSERT_TRUE(want_region.ok());
  ASSERT_EQ(region_points, want_region->size());
  for (size_t i = 0; i < want_region->size(); ++i) {
    EXPECT_EQ(region_xyz[3 * i], static_cast<float>((*want_region)[i].surfel.mean.x())) << i;
  }

  // Bad requests: each gets success = false and a message naming the problem.
  const double nan = std::nan("");
  struct Bad {
    dds::QuerySurfelsRequestDds req;
    std::string expect;
  };
  dds::QuerySurfelsRequestDds unknown_shape = box_request({0, 0, 0}, {1, 1, 1}, -1);
  unknown_shape.shape = 4;
  const Bad bad[] = {{box_request({0, nan, 0}, {1, 1, 1}, -1), "y is not finite"},
                     {box_request({0, 0, 0}, {-1, 1, 1}, -1), "inverted along x"},
                     {box_request({0, 0, 0}, {1, 1, 0}, -1), "empty"},
                     {box_request({-300, 0, 0}, {1, 1, 1}, -1), "exceeds map.server.max_extent"},
                     {box_request({0, 0, 0}, {1, 1, 1}, 11), "unknown depth 11"},
                     {sphere_request({0, 0, 0}, -2, -1), "not positive"},
                     {sphere_request({0, 0, nan}, 1, -1), "centre is not finite"},
                     {unknown_shape, "unknown shape 4"}};
  for (const Bad& b : bad) {
    const SurfelReply got = query(**q, b.req);
    EXPECT_FALSE(got.success) << b.expect;
    EXPECT_NE(got.message.find(b.expect), std::string::npos) << got.message;
    EXPECT_TRUE(got.surfels.empty());
  }
  std::vector<geometry_msgs_msg_dds__Point_> bad_points(3, {0, 0, 0});
  bad_points[1].z = std::numeric_limits<double>::infinity();
  AssociateReply bad_assoc = associate(**a, bad_points);
  EXPECT_FALSE(bad_assoc.success);
  EXPECT_NE(bad_assoc.message.find("point 1 is not finite"), std::string::npos) << bad_assoc.message;
  bad_assoc = associate(**a, std::vector<geometry_msgs_msg_dds__Point_>(100001, {0, 0, 0}));
  EXPECT_FALSE(bad_assoc.success);
  EXPECT_NE(bad_assoc.message.find("100001 points exceed map.server.max_points"), std::string::npos) << bad_assoc.message;
  region.depth = -1;  // a region is one depth
  std::string region_error;
  ASSERT_TRUE((*r)->call(region, [&](const dds::GetRegionResponseDds& rr) {
    EXPECT_FALSE(rr.success);
    region_error = rr.message;
  }, Duration::seconds(20)).ok());
  EXPECT_NE(region_error.find("unknown depth -1"), std::string::npos) << region_error;
  dds::ExportMapRequestDds bad_export{};
  bad_export.directory = const_cast<char*>((dir / "export").string().c_str());
  const std::string export_dir = (dir / "export").string();
  bad_export.directory = const_cast<char*>(export_dir.c_str());
  bad_export.formats = const_cast<char*>("ply_surfels,obj");
  std::string export_error;
  ASSERT_TRUE((*ex)->call(bad_export, [&](const dds::ExportMapResponseDds& rr) {
    EXPECT_FALSE(rr.success);
    export_error = rr.message;
  }, Duration::seconds(20)).ok());
  EXPECT_NE(export_error.find("'obj'"), std::string::npos) << export_error;

  // The server goes on: an export with the mesh, and the statistics.
  dds::ExportMapRequestDds all{};
  all.directory = const_cast<char*>(export_dir.c_str());
  all.formats = const_cast<char*>("all");
  std::set<std::string> files;
  ASSERT_TRUE((*ex)->call(all, [&](const dds::ExportMapResponseDds& rr) {
    EXPECT_TRUE(rr.success) << rr.message;
    for (uint32_t i = 0; i < rr.files._length; ++i) files.insert(fs::path(rr.files._buffer[i]).filename().string());
  }, Duration::seconds(60)).ok());
  const std::set<std::string> want_files{"map.vdb", "map_points.ply", "map_surfels.ply", "map.slictmap", "map_mesh.ply"};
  EXPECT_EQ(files, want_files);
  for (const std::string& f : want_files) EXPECT_GT(fs::file_size(fs::path(export_dir) / f), 100u) << f;
  dds::GetMapStatsRequestDds sr{};
  sr.robot_id = 0xFFFFFFFFu;
  ASSERT_TRUE((*st)->call(sr, [&](const dds::GetMapStatsResponseDds& rr) {
    EXPECT_TRUE(rr.success);
    EXPECT_EQ(rr.keyframes, 3u);
    EXPECT_EQ(rr.map_version, 3u);
    EXPECT_EQ(rr.points, reference->stats().points);
  }, Duration::seconds(20)).ok());
  const std::string log = stop(map);
  EXPECT_NE(log.find("(12 bad)"), std::string::npos) << log;
}

TEST(DdsMapQueries, AnswersWhileKeyframesArriveAgreeWithTheMapStateTheyWereTakenFrom) {
  constexpr uint32_t kDomain = slict::test::test_domain(33);
  const fs::path dir = tmp_dir("map_queries_live");
  const fs::path dumps = dir / "states";
  fs::create_directories(dumps);
  const Sequence seq = simulate("urban_loop", 20.0, dir);
  Listener listener(kDomain);
  Child map(node_argv(SLICT_MAP_SERVER_BIN, kDomain, {}, {"--snapshot-period", "0", "--dump-queried-maps", dumps.string()}),
            (dir / "map.log").string());
  Child odometry(node_argv(SLICT_ODOMETRY_BIN, kDomain, {}, {"--sensor-qos", "playback"}), (dir / "odometry.log").string());
  const dds::Participant& p = listener.participant();
  auto probe = dds::Writer<dds::KeyframeDds>::create(p, "rt/slict/keyframes", dds::QosProfile::kKeyframes);
  ASSERT_TRUE(probe.ok());
  ASSERT_TRUE(probe->wait_for_readers(2, Duration::seconds(30)));  // the map server and the listener
  auto q = QueryClient::create(p, "/slict/query_surfels");
  auto a = AssociateClient::create(p, "/slict/associate");
  ASSERT_TRUE(q.ok() && a.ok());
  ASSERT_TRUE((*q)->wait_for_service(Duration::seconds(30)) && (*a)->wait_for_service(Duration::seconds(30)));

  Child play({SLICT_PLAY_BIN, seq.bag, "--domain", std::to_string(kDomain), "--rate", "1.0", "--wait-for-subscribers",
              "1", "--quiet"},
             (dir / "play.log").string());
  const LiveQueries live = query_while(**q, **a, [&] { return play.running(); }, 60s);
  ASSERT_EQ(play.wait(120s).value_or(-1), 0) << play.log();
  // The odometry may lag behind the playback on a loaded machine: its stop processes what it buffered.
  listener.wait_settled(3s, 180s);
  stop(odometry, 60000ms);
  const std::string log = stop(map);

  // Every answer against a brute-force search over the state it names.
  const LiveQueryCounts counts = check_live_queries(live, dumps);
  EXPECT_GE(live.taken.size(), 20u);
  EXPECT_GE(counts.versions, 5u);  // answered while the map grew
  EXPECT_GT(counts.surfels, 1000u);
  EXPECT_GT(counts.matched, 1000u);
  EXPECT_NE(log.find("(0 bad)"), std::string::npos) << log;
}

}  // namespace
}  // namespace slict::test
