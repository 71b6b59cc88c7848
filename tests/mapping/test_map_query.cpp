// Map queries (map_query.hpp, surfel_index.hpp) against brute-force searches written here over the same map:
// every node's surfel tested against the region, every point's association found by testing every node.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "map_test_util.hpp"
#include "slict/mapping/map_query.hpp"
#include "slict/mapping/surfel_index.hpp"

namespace slict::mapping::test {
namespace {

/// A map of noisy planes and scattered points around an off-origin centre (negative coordinates included),
/// inserted as several keyframes at different poses.
SurfelMap make_map(AssociationKeep keep = AssociationKeep::kAll) {
  SurfelMapOptions o;
  o.leaf_size = 0.1;
  o.depth_max = 5;
  o.association.depth_max = 5;
  o.association.keep = keep;
  o.association.radius = 0.3;
  o.association.min_points = 5;
  auto map = SurfelMap::create(o);
  EXPECT_TRUE(map.ok());
  std::mt19937 rng(7);
  for (uint64_t k = 0; k < 4; ++k) {
    auto pts = plane_points(rng, 6000, 3, 8.0, 0.01);
    const auto noise = random_points(rng, 500, 8.0);
    pts.insert(pts.end(), noise.begin(), noise.end());
    Pose T;
    T.p = Eigen::Vector3d(-3.0 + 2.0 * static_cast<double>(k), 1.5, -0.7);
    T.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * static_cast<double>(k), Eigen::Vector3d::UnitZ()));
    EXPECT_TRUE(map->insert_keyframe(keyframe(k, T, cloud_of(pts))).ok());
  }
  return std::move(*map);
}

/// Brute force: every node, its surfel from NodeView::surfel(), the region's containment written out here.
std::vector<QueriedSurfel> brute_force(const SurfelMap& map, const SurfelQuery& q) {
  std::vector<QueriedSurfel> out;
  for (const auto& [key, v] : nodes_of(map)) {
    if (q.depth >= 0 && v.key.depth != q.depth) continue;
    if (v.moments.n < std::max<double>(1, q.min_points)) continue;
    const Surfel s = v.surfel();
    const Eigen::Vector3d& m = s.mean;
    bool in = false;
    if (q.region.shape == QueryRegion::Shape::kBox) {
      in = m.x() >= q.region.min.x() && m.x() <= q.region.max.x() && m.y() >= q.region.min.y() &&
           m.y() <= q.region.max.y() && m.z() >= q.region.min.z() && m.z() <= q.region.max.z();
    } else {
      const Eigen::Vector3d d = m - q.region.centre;
      in = d.x() * d.x() + d.y() * d.y() + d.z() * d.z() <= q.region.radius * q.region.radius;
    }
    if (in) out.push_back({v.key, s});
  }
  return out;  // nodes_of is ordered by (depth, x, y, z): the canonical order
}

void expect_same(const std::vector<QueriedSurfel>& got, const std::vector<QueriedSurfel>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].key, want[i].key) << what << " #" << i;
    EXPECT_EQ(got[i].surfel.mean, want[i].surfel.mean) << what << " #" << i;
    EXPECT_EQ(got[i].surfel.normal, want[i].surfel.normal) << what << " #" << i;
    EXPECT_EQ(got[i].surfel.count, want[i].surfel.count) << what << " #" << i;
    EXPECT_EQ(got[i].surfel.planarity, want[i].surfel.planarity) << what << " #" << i;
  }
}

std::vector<SurfelQuery> random_queries(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> centre(-10, 10), size(0.05, 12), unit(0, 1);
  std::uniform_int_distribution<int> depth(-1, 5), min_points(0, 30);
  std::vector<SurfelQuery> out;
  for (int i = 0; i < n; ++i) {
    SurfelQuery q;
    const Eigen::Vector3d c(centre(rng), centre(rng), centre(rng) * 0.3);
    if (unit(rng) < 0.5) {
      const Eigen::Vector3d h(size(rng) / 2, size(rng) / 2, size(rng) / 2);
      q.region = QueryRegion::box(c - h, c + h);
    } else {
      q.region = QueryRegion::sphere(c, size(rng) / 2);
    }
    q.depth = depth(rng);
    if (q.depth == 0) q.depth = -1;  // depth 0 is not stored by default
    q.min_points = static_cast<uint32_t>(min_points(rng));
    out.push_back(q);
  }
  return out;
}

TEST(MapQuery, OctreeTraversalEqualsBruteForceForBoxesAndSpheres) {
  const SurfelMap map = make_map();
  std::mt19937 rng(11);
  size_t total = 0;
  for (const SurfelQuery& q : random_queries(rng, 200)) {
    auto got = query_surfels(map, q);
    ASSERT_TRUE(got.ok()) << got.error().message;
    const auto want = brute_force(map, q);
    expect_same(*got, want, "octree");
    expect_same(query_surfels_exhaustive(map, q), want, "linear scan");
    total += want.size();
  }
  EXPECT_GT(total, 10000u);  // the queries found something to compare
}

TEST(MapQuery, WholeMapBoxFindsEveryNode) {
  const SurfelMap map = make_map();
  SurfelQuery q;
  q.region = QueryRegion::box(Eigen::Vector3d::Constant(-60), Eigen::Vector3d::Constant(60));
  auto got = query_surfels(map, q);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->size(), nodes_of(map).size());
}

TEST(MapQuery, CgalKdTreeEqualsBruteForce) {
  const SurfelMap map = make_map();
  const SurfelIndex index(collect_surfels(map));
  EXPECT_EQ(index.size(), nodes_of(map).size());
  std::mt19937 rng(12);
  size_t total = 0;
  for (const SurfelQuery& q : random_queries(rng, 200)) {
    const auto want = brute_force(map, q);
    expect_same(index.query(q), want, "cgal");
    total += want.size();
  }
  EXPECT_GT(total, 10000u);  // the queries found something to compare
}

/// Brute force association: every node tested (SurfelMap::associate_exhaustive), then the best one.
void expect_associations_match(AssociationKeep keep) {
  const SurfelMap map = make_map(keep);
  std::mt19937 rng(13);
  std::vector<Eigen::Vector3d> points = random_points(rng, 500, 9.0);
  const auto on_planes = plane_points(rng, 1500, 3, 8.0, 0.02);
  points.insert(points.end(), on_planes.begin(), on_planes.end());
  std::vector<double> ranges(points.size());
  for (size_t i = 0; i < points.size(); ++i) ranges[i] = 1.0 + static_cast<double>(i % 40);
  auto got = associate_points(map, points, ranges);
  ASSERT_TRUE(got.ok()) << got.error().message;
  ASSERT_EQ(got->size(), points.size());
  size_t matched = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    std::vector<SurfelMatch> all;
    map.associate_exhaustive(points[i], ranges[i], map.options().association, all);
    const PointAssociation& a = (*got)[i];
    ASSERT_EQ(a.matches, all.size()) << i;
    if (all.empty()) continue;
    ++matched;
    // The best by score, written out here.
    size_t best = 0;
    for (size_t k = 1; k < all.size(); ++k) {
      if (all[k].score > all[best].score) best = k;
    }
    EXPECT_EQ(a.best.score, all[best].score) << i;
    EXPECT_NEAR(a.best.distance, a.best.normal.dot(points[i] - a.best.mean), 1e-9) << i;  // the residual
    EXPECT_NEAR(a.best.distance, all[best].distance, 1e-6) << i;
  }
  EXPECT_GT(matched, 200u);
}

TEST(MapQuery, AssociationEqualsExhaustiveSearchKeepAll) { expect_associations_match(AssociationKeep::kAll); }
TEST(MapQuery, AssociationEqualsExhaustiveSearchKeepFinest) { expect_associations_match(AssociationKeep::kFinest); }

std::string error_of(const SurfelMap& map, const SurfelQuery& q) {
  auto r = query_surfels(map, q);
  return r.ok() ? "(no error)" : r.error().message;
}

TEST(MapQuery, BadRequestsNameTheProblem) {
  const SurfelMap map = make_map();
  const double nan = std::nan("");
  SurfelQuery q;
  q.region = QueryRegion::box({0, 0, nan}, {1, 1, 1});
  EXPECT_NE(error_of(map, q).find("z is not finite"), std::string::npos) << error_of(map, q);
  q.region = QueryRegion::box({0, 2, 0}, {1, 1, 1});
  EXPECT_NE(error_of(map, q).find("inverted along y"), std::string::npos) << error_of(map, q);
  q.region = QueryRegion::box({0, 0, 1}, {1, 1, 1});
  EXPECT_NE(error_of(map, q).find("empty"), std::string::npos) << error_of(map, q);
  q.region = QueryRegion::box({0, 0, 0}, {1, 1, 500});
  EXPECT_NE(error_of(map, q).find("max_extent"), std::string::npos) << error_of(map, q);
  q.region = QueryRegion::sphere({0, 0, 0}, 0);
  EXPECT_NE(error_of(map, q).find("radius 0 is not positive"), std::string::npos) << error_of(map, q);
  q.region = QueryRegion::sphere({0, 0, 0}, nan);
  EXPECT_NE(error_of(map, q).find("not positive"), std::string::npos) << error_of(map, q);
  q.region = QueryRegion::sphere({nan, 0, 0}, 1);
  EXPECT_NE(error_of(map, q).find("centre is not finite"), std::string::npos) << error_of(map, q);
  q.region = QueryRegion::sphere({0, 0, 0}, 150);
  EXPECT_NE(error_of(map, q).find("max_extent"), std::string::npos) << error_of(map, q);
  q.region = QueryRegion::box({0, 0, 0}, {1, 1, 1});
  q.depth = 9;
  EXPECT_NE(error_of(map, q).find("unknown depth 9"), std::string::npos) << error_of(map, q);
  q.depth = 0;  // not stored without keep_leaves
  EXPECT_NE(error_of(map, q).find("unknown depth 0"), std::string::npos) << error_of(map, q);
  q.depth = -1;
  q.region.shape = static_cast<QueryRegion::Shape>(7);
  EXPECT_NE(error_of(map, q).find("unknown shape 7"), std::string::npos) << error_of(map, q);

  std::vector<Eigen::Vector3d> points(3, Eigen::Vector3d::Zero());
  points[2].y() = std::numeric_limits<double>::infinity();
  auto a = associate_points(map, points, {});
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("point 2 is not finite"), std::string::npos) << a.error().message;
  points[2].y() = 0;
  const std::vector<double> two_ranges{1, 2};
  a = associate_points(map, points, two_ranges);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("2 ranges for 3 points"), std::string::npos) << a.error().message;
  // fuzz_map_requests: a denormal range made the score -inf in the reply. 0 is "no range".
  for (const double bad : {4.9e-324, 1e-9, -1.0}) {
    const std::vector<double> ranges{1, 0, bad};
    a = associate_points(map, points, ranges);
    ASSERT_FALSE(a.ok()) << bad;
    EXPECT_NE(a.error().message.find("range 2 is"), std::string::npos) << a.error().message;
  }
  const std::vector<double> fine{1, 0, 1e-3};
  EXPECT_TRUE(associate_points(map, points, fine).ok());
  const std::vector<Eigen::Vector3d> many(static_cast<size_t>(map.options().server.max_points) + 1, Eigen::Vector3d::Zero());
  a = associate_points(map, many, {});
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("exceed map.server.max_points"), std::string::npos) << a.error().message;
}

TEST(MapQuery, AnAnswerBeyondTheSurfelCapIsAnErrorNotATruncation) {
  const SurfelMap map = make_map();
  SurfelMapOptions o = map.options();
  o.server.max_surfels = 10;
  auto capped = SurfelMap::create(o);
  ASSERT_TRUE(capped.ok());
  for (uint64_t id : map.keyframe_ids()) ASSERT_TRUE(capped->insert_keyframe(*map.find_keyframe(id)).ok());
  SurfelQuery q;
  q.region = QueryRegion::box(Eigen::Vector3d::Constant(-50), Eigen::Vector3d::Constant(50));
  EXPECT_NE(error_of(*capped, q).find("more than map.server.max_surfels (10)"), std::string::npos) << error_of(*capped, q);
  q.region = QueryRegion::box(Eigen::Vector3d::Constant(-0.01), Eigen::Vector3d::Constant(0.01));
  EXPECT_TRUE(query_surfels(*capped, q).ok());
}

TEST(MapQuery, OptionsRejectAMeshDepthTheMapDoesNotStore) {
  SurfelMapOptions o;
  o.server.mesh_depth = 0;
  const Status s = o.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("server.mesh_depth (0)"), std::string::npos) << s.error().message;
  o.server.mesh_depth = 2;
  o.server.max_extent = -1;
  EXPECT_FALSE(o.validate().ok());
}

}  // namespace
}  // namespace slict::mapping::test
