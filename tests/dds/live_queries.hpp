#pragma once
// Map queries over DDS while the map grows, checked afterwards: each answer against a brute-force search over
// the map state it names (slict_map_server --dump-queried-maps saves every state a query was answered from).
// Shared by tests/dds/test_map_queries.cpp and tests/dds/test_fleet.cpp.
#include <functional>
#include <random>
#include <set>

#include "node_fixture.hpp"
#include "slict/app/system_options.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/mapping/map_file.hpp"
#include "slict/mapping/map_query.hpp"

namespace slict::test {

using QueryClient = dds::ServiceClient<dds::QuerySurfelsRequestDds, dds::QuerySurfelsResponseDds>;
using AssociateClient = dds::ServiceClient<dds::AssociateRequestDds, dds::AssociateResponseDds>;
using RegionClient = dds::ServiceClient<dds::GetRegionRequestDds, dds::GetRegionResponseDds>;
using StatsClient = dds::ServiceClient<dds::GetMapStatsRequestDds, dds::GetMapStatsResponseDds>;
using ExportClient = dds::ServiceClient<dds::ExportMapRequestDds, dds::ExportMapResponseDds>;

inline mapping::SurfelMapOptions sim_map_options() {
  app::SystemOptions o;
  const Status s = load_options_from_file(config_path("sim.yaml"), o, {});
  EXPECT_TRUE(s.ok()) << s.error().message;
  return o.map;
}

/// A reply copied out of its loan.
struct SurfelReply {
  bool success = false;
  std::string message;
  uint64_t version = 0, keyframes = 0;
  std::vector<Surfel> surfels;
};

struct AssociateReply {
  bool success = false;
  std::string message;
  uint64_t version = 0, keyframes = 0;
  std::vector<slict_msgs_msg_dds__SurfelAssociation_> associations;
};

inline Surfel from_dds(const slict_msgs_msg_dds__Surfel_& s) {
  Surfel o;
  o.mean = {s.mean.x, s.mean.y, s.mean.z};
  o.normal = {s.normal.x, s.normal.y, s.normal.z};
  o.planarity = s.planarity;
  o.count = s.count;
  o.depth = s.depth;
  return o;
}

inline dds::QuerySurfelsRequestDds box_request(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int depth) {
  dds::QuerySurfelsRequestDds r{};
  r.shape = 0;
  r.min = {lo.x(), lo.y(), lo.z()};
  r.max = {hi.x(), hi.y(), hi.z()};
  r.depth = depth;
  return r;
}

inline dds::QuerySurfelsRequestDds sphere_request(const Eigen::Vector3d& c, double radius, int depth) {
  dds::QuerySurfelsRequestDds r{};
  r.shape = 1;
  r.centre = {c.x(), c.y(), c.z()};
  r.radius = radius;
  r.depth = depth;
  return r;
}

inline mapping::SurfelQuery to_query(const dds::QuerySurfelsRequestDds& r) {
  mapping::SurfelQuery q;
  q.region = r.shape == 1 ? mapping::QueryRegion::sphere({r.centre.x, r.centre.y, r.centre.z}, r.radius)
                          : mapping::QueryRegion::box({r.min.x, r.min.y, r.min.z}, {r.max.x, r.max.y, r.max.z});
  q.depth = r.depth;
  q.min_points = r.min_points;
  return q;
}

/// What every query reply carries besides its answer.
template <class Copy, class Reply>
void copy_reply_header(Copy& out, const Reply& r) {
  out.success = r.success;
  out.message = r.message ? r.message : "";
  out.version = r.map_version;
  out.keyframes = r.keyframes;
}

/// How long a reply may take while the map server takes keyframes in (time_scale(): sanitizer builds).
inline Duration reply_bound() { return Duration::seconds(20.0 * time_scale()); }

inline SurfelReply query(QueryClient& c, const dds::QuerySurfelsRequestDds& req) {
  SurfelReply out;
  const Status s = c.call(req, [&](const dds::QuerySurfelsResponseDds& r) {
    copy_reply_header(out, r);
    for (uint32_t i = 0; i < r.surfels._length; ++i) out.surfels.push_back(from_dds(r.surfels._buffer[i]));
  }, reply_bound());
  EXPECT_TRUE(s.ok()) << s.error().message;
  return out;
}

inline AssociateReply associate(AssociateClient& c, std::vector<geometry_msgs_msg_dds__Point_> points) {
  dds::AssociateRequestDds req{};
  req.points._length = req.points._maximum = static_cast<uint32_t>(points.size());
  req.points._buffer = points.data();
  AssociateReply out;
  const Status s = c.call(req, [&](const dds::AssociateResponseDds& r) {
    copy_reply_header(out, r);
    out.associations.assign(r.associations._buffer, r.associations._buffer + r.associations._length);
  }, reply_bound());
  EXPECT_TRUE(s.ok()) << s.error().message;
  return out;
}

/// The reply's surfels equal the brute-force answer, value for value (floats as sent).
inline void expect_surfels_equal(const std::vector<Surfel>& got, const std::vector<mapping::QueriedSurfel>& want,
                          const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < got.size(); ++i) {
    const Surfel& w = want[i].surfel;
    ASSERT_EQ(got[i].depth, w.depth) << what << " #" << i;
    EXPECT_EQ(got[i].count, w.count) << what << " #" << i;
    EXPECT_EQ(got[i].mean, w.mean) << what << " #" << i;
    EXPECT_EQ(got[i].normal, w.normal) << what << " #" << i;
    EXPECT_EQ(static_cast<float>(got[i].planarity), static_cast<float>(w.planarity)) << what << " #" << i;
  }
}

/// The reply's associations equal an exhaustive search over `map` (every node tested).
inline void expect_associations_equal(const AssociateReply& got, const mapping::SurfelMap& map,
                               const std::vector<geometry_msgs_msg_dds__Point_>& points, size_t* matched) {
  ASSERT_EQ(got.associations.size(), points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p(points[i].x, points[i].y, points[i].z);
    std::vector<mapping::SurfelMatch> all;
    map.associate_exhaustive(p, 0, map.options().association, all);
    const auto& a = got.associations[i];
    ASSERT_EQ(a.matches, all.size()) << "point " << i;
    if (all.empty()) continue;
    ++*matched;
    double best = -1e9;
    for (const auto& m : all) best = std::max(best, m.score);
    EXPECT_EQ(a.score, best) << "point " << i;
    const Eigen::Vector3d mean(a.surfel.mean.x, a.surfel.mean.y, a.surfel.mean.z);
    const Eigen::Vector3d normal(a.surfel.normal.x, a.surfel.normal.y, a.surfel.normal.z);
    EXPECT_NEAR(a.residual, normal.dot(p - mean), 1e-9) << "point " << i;
  }
}

/// One answer and the request it answered.
struct Taken {
  dds::QuerySurfelsRequestDds request{};
  SurfelReply reply;
};
struct TakenAssociation {
  std::vector<geometry_msgs_msg_dds__Point_> points;
  AssociateReply reply;
};
struct LiveQueries {
  std::vector<Taken> taken;
  std::vector<TakenAssociation> associations;
};

/// Queries as fast as the answers come while `running()` (at most `bound`): boxes and spheres of centres
/// uniform within `half_extent` m of `centre` in x and y, and associations of points near the surfels the last
/// answer held.
inline LiveQueries query_while(QueryClient& q, AssociateClient& a, const std::function<bool()>& running,
                               std::chrono::seconds bound, const Eigen::Vector3d& centre = Eigen::Vector3d::Zero(),
                               double half_extent = 15.0) {
  LiveQueries out;
  std::vector<Taken>& taken = out.taken;
  std::vector<TakenAssociation>& associations = out.associations;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<geometry_msgs_msg_dds__Point_> near;
  const auto t_end = std::chrono::steady_clock::now() + bound;
  while (running() && std::chrono::steady_clock::now() < t_end) {
    const Eigen::Vector3d c = centre + Eigen::Vector3d(half_extent * u(rng), half_extent * u(rng), 0);
    Taken t;
    t.request = taken.size() % 2 == 0 ? box_request(c - Eigen::Vector3d(6, 6, 3), c + Eigen::Vector3d(6, 6, 3), -1)
                                      : sphere_request(c, 8, 2);
    t.reply = query(q, t.request);
    EXPECT_TRUE(t.reply.success) << t.reply.message;
    if (!t.reply.success) return out;
    near.clear();
    for (size_t i = 0; i < t.reply.surfels.size() && near.size() < 1000; i += 3) {
      const Surfel& s = t.reply.surfels[i];
      const Eigen::Vector3d f = s.mean + 0.05 * u(rng) * s.normal + 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      near.push_back({f.x(), f.y(), f.z()});
    }
    taken.push_back(std::move(t));
    if (!near.empty()) {
      TakenAssociation ta;
      ta.points = near;
      ta.reply = associate(a, near);
      EXPECT_TRUE(ta.reply.success) << ta.reply.message;
      if (!ta.reply.success) return out;
      associations.push_back(std::move(ta));
    }
    std::this_thread::sleep_for(100ms);
  }
  return out;
}

struct LiveQueryCounts {
  size_t versions = 0, surfels = 0, matched = 0;
};

/// Every answer of `live` against a brute-force search over the state it names, saved in `dumps`.
inline LiveQueryCounts check_live_queries(const LiveQueries& live, const fs::path& dumps) {
  LiveQueryCounts out;
  const mapping::SurfelMapOptions options = sim_map_options();
  std::set<uint64_t> versions;
  size_t surfels = 0, matched = 0;
  const auto load_state = [&](uint64_t version) {
    const fs::path state = dumps / ("map_v" + std::to_string(version) + ".slictmap");
    auto m = mapping::load_map(state.string(), options.association);
    EXPECT_TRUE(m.ok()) << state << ": " << (m.ok() ? "" : m.error().message);
    return m;
  };
  for (const Taken& t : live.taken) {
    auto m = load_state(t.reply.version);
    if (!m.ok()) return out;
    EXPECT_EQ(m->stats().keyframes, t.reply.keyframes);
    expect_surfels_equal(t.reply.surfels, mapping::query_surfels_exhaustive(*m, to_query(t.request)),
                         "version " + std::to_string(t.reply.version));
    versions.insert(t.reply.version);
    surfels += t.reply.surfels.size();
  }
  for (const TakenAssociation& ta : live.associations) {
    auto m = load_state(ta.reply.version);
    if (!m.ok()) return out;
    expect_associations_equal(ta.reply, *m, ta.points, &matched);
    versions.insert(ta.reply.version);
  }
  std::printf("%zu queries (%zu surfels) and %zu associations (%zu points matched) over %zu map states\n",
              live.taken.size(), surfels, live.associations.size(), matched, versions.size());
  out.versions = versions.size();
  out.surfels = surfels;
  out.matched = matched;
  return out;
}

}  // namespace slict::test
