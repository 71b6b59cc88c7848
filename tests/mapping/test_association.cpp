// The association query (METHOD.md step 4) against brute force over all nodes, touching cubes, the
// finest-depth rule, and the batch query.
#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "map_test_util.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace slict::mapping {
namespace {

bool before(const SurfelMatch& a, const SurfelMatch& b) {
  return test::tuple_of(a.voxel) < test::tuple_of(b.voxel);
}

void expect_same(std::vector<SurfelMatch> a, std::vector<SurfelMatch> b) {
  std::sort(a.begin(), a.end(), before);
  std::sort(b.begin(), b.end(), before);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].voxel, b[i].voxel);
    EXPECT_EQ(a[i].count, b[i].count);
    EXPECT_EQ(a[i].planarity, b[i].planarity);
    EXPECT_EQ(a[i].mean, b[i].mean);
    EXPECT_EQ(a[i].normal, b[i].normal);
    EXPECT_EQ(a[i].distance, b[i].distance);
    EXPECT_EQ(a[i].score, b[i].score);
  }
}

SurfelMap planar_map(std::mt19937& rng, const SurfelMapOptions& o, int keyframes, double extent) {
  auto m = SurfelMap::create(o);
  EXPECT_TRUE(m.ok()) << m.error().to_string();
  SurfelMap map = std::move(m).value();
  for (int k = 0; k < keyframes; ++k) {
    auto cloud = test::cloud_of(test::plane_points(rng, 6000, 5, extent, 0.01));
    const Pose T(Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d::UnitZ())),
                 Eigen::Vector3d(0.2 * k, -0.1 * k, 0.05 * k));
    EXPECT_TRUE(map.insert_keyframe(test::keyframe(static_cast<uint64_t>(k), T, cloud)).ok());
  }
  return map;
}

std::vector<Eigen::Vector3d> query_points(std::mt19937& rng, const SurfelMap& map, size_t n, double jitter) {
  std::vector<Eigen::Vector3d> all;
  for (uint64_t id : map.keyframe_ids()) {
    const Keyframe& kf = *map.find_keyframe(id);
    for (const Point& p : kf.cloud_body->points) all.push_back(kf.T_world_body * p.xyz_d());
  }
  std::uniform_int_distribution<size_t> pick(0, all.size() - 1);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::vector<Eigen::Vector3d> q(n);
  for (auto& p : q) p = all[pick(rng)] + Eigen::Vector3d(u(rng), u(rng), u(rng));
  return q;
}

struct Case {
  double leaf;
  int depth_max;
  bool keep_leaves;
  double radius;
  AssociationKeep keep;
};

class AssociationVsBruteForce : public ::testing::TestWithParam<Case> {};

TEST_P(AssociationVsBruteForce, SameMatches) {
  const Case c = GetParam();
  std::mt19937 rng(20);
  SurfelMapOptions o;
  o.leaf_size = c.leaf;
  o.depth_max = c.depth_max;
  o.keep_leaves = c.keep_leaves;
  o.association.depth_max = c.depth_max;
  o.association.radius = c.radius;
  o.association.keep = c.keep;
  const SurfelMap map = planar_map(rng, o, 3, 4.0);
  size_t associated = 0, total = 0;
  for (const auto& p : query_points(rng, map, 300, 0.3)) {
    std::vector<SurfelMatch> fast, brute;
    const double range = p.norm();
    map.associate(p, range, fast);
    map.associate_exhaustive(p, range, o.association, brute);
    expect_same(fast, brute);
    if (!fast.empty()) ++associated;
    total += fast.size();
    for (const auto& m : fast) {
      EXPECT_GE(m.voxel.depth, 1);
      EXPECT_LE(m.voxel.depth, c.depth_max);
      EXPECT_GE(m.count, 10u);
      EXPECT_GT(m.planarity, m.voxel.depth == 1 ? 0.2 : 0.6);
      EXPECT_LT(std::abs(m.distance), 0.3);
      // the reported distance is the point-to-plane distance of the reported surfel
      EXPECT_NEAR(m.distance, m.normal.dot(p - m.mean), 1e-6);
    }
    if (c.keep == AssociationKeep::kFinest) {
      EXPECT_LE(fast.size(), 1u);
    }
  }
  EXPECT_GT(associated, 50u);  // query points within 0.3 m of sparse planes: many associate
  if (c.keep == AssociationKeep::kAll) {
    EXPECT_GT(total, associated);  // several scales per point
  }
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, AssociationVsBruteForce,
    ::testing::Values(Case{0.05, 6, false, 0.1, AssociationKeep::kAll},
                      Case{0.05, 6, false, 0.1, AssociationKeep::kFinest},
                      Case{0.1, 4, true, 0.1, AssociationKeep::kAll},
                      Case{0.05, 6, false, 0.45, AssociationKeep::kAll},   // sphere larger than depth-2 voxels
                      Case{0.125, 3, false, 0.25, AssociationKeep::kAll}));

TEST(Association, FinestKeepsTheFinestDepthThatScores) {
  std::mt19937 rng(21);
  SurfelMapOptions o;
  const SurfelMap map = planar_map(rng, o, 2, 3.0);
  AssociationOptions all = o.association, finest = o.association;
  finest.keep = AssociationKeep::kFinest;
  size_t checked = 0;
  for (const auto& p : query_points(rng, map, 400, 0.2)) {
    const double range = 5.0;
    std::vector<SurfelMatch> every, one;
    map.associate(p, range, all, every);
    map.associate(p, range, finest, one);
    // Reference rule from the full list: per depth the nearest, then the finest depth with score > min_score.
    std::optional<SurfelMatch> expected;
    for (int d = 1; d <= o.association.depth_max && !expected; ++d) {
      const SurfelMatch* best = nullptr;
      for (const auto& m : every) {
        if (m.voxel.depth == d && (!best || std::abs(m.distance) < std::abs(best->distance))) best = &m;
      }
      if (best && best->score > o.association.min_score) expected = *best;
    }
    ASSERT_EQ(one.size(), expected ? 1u : 0u);
    if (expected) {
      EXPECT_EQ(one[0].voxel, expected->voxel);
      EXPECT_DOUBLE_EQ(one[0].score, (1.0 - 0.9 * std::abs(expected->distance) / range) * expected->planarity);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100u);
}

TEST(Association, CubesThatOnlyTouchTheSphereAreIncluded) {
  // Leaf 0.125 m and radii that are dyadic, so gap == r exactly. One planar patch fills voxel
  // (depth 2, x 7): its cube is [3.5, 4.0) in x, and 4.0 is also the face of the coarsest voxel (depth 3),
  // so a point beyond it lies in the neighbouring coarsest voxel.
  SurfelMapOptions o;
  o.leaf_size = 0.125;
  o.depth_max = 3;
  o.association.depth_max = 3;
  o.association.min_planarity = 0.5;
  o.association.min_planarity_depth_1 = 0.5;
  o.association.max_distance = 10.0;
  auto created = SurfelMap::create(o);
  ASSERT_TRUE(created.ok());
  SurfelMap map = std::move(created).value();
  std::vector<Eigen::Vector3d> patch;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) patch.push_back({3.52 + 0.046 * i, 0.52 + 0.046 * j, 0.75});
  }
  ASSERT_TRUE(map.insert_keyframe(test::keyframe(0, Pose(), test::cloud_of(patch))).ok());
  const VoxelKey target{2, 7, 1, 1};  // [3.5, 4) x [0.5, 1) x [0.5, 1)
  ASSERT_TRUE(map.find_node(target).has_value());
  struct Probe {
    Eigen::Vector3d p;
    double r;
  };
  const std::vector<Probe> touching = {
      {{4.25, 0.75, 0.75}, 0.25},          // face: gap (0.25, 0, 0)
      {{4.1875, 1.25, 0.75}, 0.3125},      // edge: gaps (0.1875, 0.25, 0)
      {{4.125, 1.25, 0.25}, 0.375},        // corner: gaps (0.125, 0.25, 0.25)
  };
  for (const Probe& pr : touching) {
    AssociationOptions a = o.association;
    a.radius = pr.r;
    std::vector<SurfelMatch> fast, brute;
    map.associate(pr.p, 0, a, fast);
    map.associate_exhaustive(pr.p, 0, a, brute);
    expect_same(fast, brute);
    EXPECT_TRUE(std::any_of(fast.begin(), fast.end(), [&](const SurfelMatch& m) { return m.voxel == target; }))
        << "touching cube missed for r = " << pr.r;
    // Just beyond touching: the cube is out.
    a.radius = std::nextafter(pr.r, 0.0);
    fast.clear();
    map.associate(pr.p, 0, a, fast);
    EXPECT_FALSE(std::any_of(fast.begin(), fast.end(), [&](const SurfelMatch& m) { return m.voxel == target; }));
  }
}

TEST(Association, BatchEqualsOneByOne) {
  std::mt19937 rng(22);
  SurfelMapOptions o;
  const SurfelMap map = planar_map(rng, o, 2, 3.0);
  const auto pts = query_points(rng, map, 3000, 0.2);
  std::vector<double> ranges(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) ranges[i] = 1.0 + static_cast<double>(i % 7);
  for (const AssociationKeep keep : {AssociationKeep::kAll, AssociationKeep::kFinest}) {
    AssociationOptions a = o.association;
    a.keep = keep;
    AssociationBatch batch;
    map.associate_batch(pts, ranges, a, batch);
    ASSERT_EQ(batch.points(), pts.size());
    size_t associated = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      std::vector<SurfelMatch> one;
      map.associate(pts[i], ranges[i], a, one);
      const auto got = batch.of(i);
      expect_same(std::vector<SurfelMatch>(got.begin(), got.end()), one);
      if (!one.empty()) ++associated;
    }
    EXPECT_EQ(batch.associated_points(), associated);
  }
}

TEST(Association, EmptyMapAndFarPointsGiveNothing) {
  auto created = SurfelMap::create(SurfelMapOptions{});
  ASSERT_TRUE(created.ok());
  std::vector<SurfelMatch> out;
  created->associate(Eigen::Vector3d(1, 2, 3), 1.0, out);
  created->associate(Eigen::Vector3d(1e12, 0, 0), 1.0, out);
  created->associate(Eigen::Vector3d(std::nan(""), 0, 0), 1.0, out);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace slict::mapping
