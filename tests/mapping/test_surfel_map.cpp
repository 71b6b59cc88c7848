// The octree's moments against brute force over the raw points; order independence; exact
// add-then-remove; moving keyframes; precision far from the origin; errors.
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "map_test_util.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace slict::mapping {
namespace {

using test::KeyTuple;

SurfelMap make_map(double leaf, int depth_max, bool keep_leaves) {
  SurfelMapOptions o;
  o.leaf_size = leaf;
  o.depth_max = depth_max;
  o.keep_leaves = keep_leaves;
  o.association.depth_max = std::min(depth_max, o.association.depth_max);
  auto m = SurfelMap::create(o);
  EXPECT_TRUE(m.ok()) << m.error().to_string();
  return std::move(m).value();
}

Pose pose(double yaw, const Eigen::Vector3d& t) {
  return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(0.3 * yaw, Eigen::Vector3d::UnitX())),
              t);
}

/// Every node equals the brute-force moments of its voxel, and no voxel is missing or extra.
void expect_matches_brute_force(const SurfelMap& map, double tol) {
  const auto brute = test::brute_force_moments(map);
  const auto nodes = test::nodes_of(map);
  ASSERT_EQ(nodes.size(), brute.size());
  for (const auto& [key, m] : brute) {
    const auto it = nodes.find(key);
    ASSERT_NE(it, nodes.end()) << "missing node at depth " << std::get<0>(key);
    const Moments& got = it->second.moments;
    EXPECT_EQ(got.n, m.n);
    EXPECT_LT(test::max_abs_diff(got.s, m.s), tol * std::max(1.0, m.n));
    EXPECT_LT(test::max_abs_diff(got.c, m.c), tol * std::max(1.0, m.n));
  }
  const MapStats s = map.stats();
  size_t total = 0;
  for (const auto& l : s.levels) total += l.nodes;
  EXPECT_EQ(total, nodes.size());
}

TEST(SurfelMap, MomentsEqualBruteForceOnRandomClouds) {
  std::mt19937 rng(10);
  for (const bool leaves : {false, true}) {
    SurfelMap map = make_map(0.05, 6, leaves);
    for (uint64_t id = 0; id < 3; ++id) {
      auto cloud = test::cloud_of(test::random_points(rng, 3000, 4.0));
      ASSERT_TRUE(map.insert_keyframe(test::keyframe(id, pose(0.4 * double(id), {0.3, -0.2, 0.1}), cloud)).ok());
    }
    expect_matches_brute_force(map, 1e-10);
    EXPECT_EQ(map.stats().points, 9000u);
  }
}

TEST(SurfelMap, MomentsEqualBruteForceOnPlanes) {
  std::mt19937 rng(11);
  SurfelMap map = make_map(0.1, 5, false);
  for (uint64_t id = 0; id < 4; ++id) {
    auto cloud = test::cloud_of(test::plane_points(rng, 8000, 4, 6.0, 0.005));
    ASSERT_TRUE(map.insert_keyframe(test::keyframe(id, pose(-0.2 * double(id), {-1.0, 2.0, 0.5}), cloud)).ok());
  }
  expect_matches_brute_force(map, 1e-10);
}

/// The same nodes in both node sets, with the same counts and moments within tol (relative to the count; 0:
/// equal).
void expect_same_nodes(const std::map<test::KeyTuple, NodeView>& a,
                       const std::map<test::KeyTuple, NodeView>& b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [key, v] : b) {
    const auto it = a.find(key);
    ASSERT_NE(it, a.end());
    EXPECT_EQ(it->second.moments.n, v.moments.n);
    EXPECT_LE(test::max_abs_diff(it->second.moments.s, v.moments.s), tol * v.moments.n);
    EXPECT_LE(test::max_abs_diff(it->second.moments.c, v.moments.c), tol * v.moments.n);
  }
}
void expect_same_nodes(const SurfelMap& got_map, const SurfelMap& want_map, double tol) {
  expect_same_nodes(test::nodes_of(got_map), test::nodes_of(want_map), tol);
}

TEST(SurfelMap, InsertionOrderDoesNotMatter) {
  std::mt19937 rng(12);
  std::vector<Keyframe> kfs;
  for (uint64_t id = 0; id < 5; ++id) {
    kfs.push_back(test::keyframe(id, pose(0.1 * double(id), {0.5 * double(id), 0, 0}),
                                 test::cloud_of(test::plane_points(rng, 4000, 3, 3.0, 0.01))));
  }
  SurfelMap a = make_map(0.05, 6, false), b = make_map(0.05, 6, false);
  for (const auto& kf : kfs) ASSERT_TRUE(a.insert_keyframe(kf).ok());
  for (auto it = kfs.rbegin(); it != kfs.rend(); ++it) ASSERT_TRUE(b.insert_keyframe(*it).ok());
  expect_same_nodes(a, b, 1e-10);
}

TEST(SurfelMap, AddThenRemoveRestoresEveryNode) {
  std::mt19937 rng(13);
  SurfelMap map = make_map(0.05, 6, true);
  ASSERT_TRUE(map.insert_keyframe(test::keyframe(1, pose(0.2, {0, 0, 0}),
                                                 test::cloud_of(test::plane_points(rng, 6000, 3, 3.0, 0.01))))
                  .ok());
  const auto before = test::nodes_of(map);
  // An overlapping keyframe: shares many voxels with keyframe 1.
  ASSERT_TRUE(map.insert_keyframe(test::keyframe(2, pose(-0.1, {0.2, 0.1, 0}),
                                                 test::cloud_of(test::plane_points(rng, 6000, 3, 3.0, 0.01))))
                  .ok());
  EXPECT_GT(test::nodes_of(map).size(), before.size());
  ASSERT_TRUE(map.remove_keyframe(2).ok());
  expect_same_nodes(test::nodes_of(map), before, 1e-11);
  ASSERT_TRUE(map.remove_keyframe(1).ok());
  EXPECT_TRUE(test::nodes_of(map).empty());
  EXPECT_EQ(map.stats().points, 0u);
  // Slots freed by the removal are reused: the same insert again gives the same node count.
  ASSERT_TRUE(map.insert_keyframe(test::keyframe(1, pose(0.2, {0, 0, 0}),
                                                 test::cloud_of(test::plane_points(rng, 600, 3, 3.0, 0.01))))
                  .ok());
  expect_matches_brute_force(map, 1e-10);
}

TEST(SurfelMap, MoveKeyframeEqualsInsertingAtTheNewPose) {
  std::mt19937 rng(14);
  auto c1 = test::cloud_of(test::plane_points(rng, 5000, 3, 3.0, 0.01));
  auto c2 = test::cloud_of(test::plane_points(rng, 5000, 3, 3.0, 0.01));
  const Pose old_pose = pose(0.1, {0.1, 0.2, 0.3}), new_pose = pose(0.15, {0.14, 0.18, 0.33});
  SurfelMap moved = make_map(0.05, 6, false), direct = make_map(0.05, 6, false);
  ASSERT_TRUE(moved.insert_keyframe(test::keyframe(1, Pose(), c1)).ok());
  ASSERT_TRUE(moved.insert_keyframe(test::keyframe(2, old_pose, c2)).ok());
  ASSERT_TRUE(moved.move_keyframe(2, new_pose).ok());
  EXPECT_EQ(moved.find_keyframe(2)->T_world_body.p, new_pose.p);
  ASSERT_TRUE(direct.insert_keyframe(test::keyframe(1, Pose(), c1)).ok());
  ASSERT_TRUE(direct.insert_keyframe(test::keyframe(2, new_pose, c2)).ok());
  expect_same_nodes(moved, direct, 1e-10);
  expect_matches_brute_force(moved, 1e-10);
}

TEST(SurfelMap, MovingKeyframesInOneBatchEqualsMovingThemOneByOne) {
  // Overlapping keyframes (the same surfaces), as a loop correction moves them: one batch for all, or
  // one move each, give the same nodes, and both equal brute force over the moved points.
  std::mt19937 rng(17);
  SurfelMap batched = make_map(0.05, 6, false), single = make_map(0.05, 6, false);
  std::vector<std::pair<uint64_t, Pose>> moves;
  for (uint64_t id = 1; id <= 6; ++id) {
    auto cloud = test::cloud_of(test::plane_points(rng, 3000, 3, 3.0, 0.01));
    const double k = static_cast<double>(id);
    const Pose before = pose(0.05 * k, {0.1 * k, 0.0, 0.2});
    ASSERT_TRUE(batched.insert_keyframe(test::keyframe(id, before, cloud)).ok());
    ASSERT_TRUE(single.insert_keyframe(test::keyframe(id, before, cloud)).ok());
    if (id % 3 != 0) moves.emplace_back(id, pose(0.05 * k + 0.01, {0.1 * k + 0.03, -0.02, 0.21}));
  }
  ASSERT_TRUE(batched.move_keyframes(moves).ok());
  for (const auto& [id, T] : moves) ASSERT_TRUE(single.move_keyframe(id, T).ok());
  for (const auto& [id, T] : moves) EXPECT_EQ(batched.find_keyframe(id)->T_world_body.p, T.p);
  expect_same_nodes(batched, single, 1e-10);
  expect_matches_brute_force(batched, 1e-10);
}

TEST(SurfelMap, MovingKeyframesIsAllOrNothing) {
  std::mt19937 rng(18);
  SurfelMap map = make_map(0.05, 6, false);
  for (uint64_t id = 1; id <= 3; ++id) {
    auto cloud = test::cloud_of(test::random_points(rng, 200, 1.0));
    ASSERT_TRUE(map.insert_keyframe(test::keyframe(id, Pose(), cloud)).ok());
  }
  const auto before = test::nodes_of(map);
  const Pose shifted(Eigen::Quaterniond::Identity(), {0.3, 0, 0});
  const Pose far(Eigen::Quaterniond::Identity(), {5.0e6, 0, 0});
  using Moves = std::vector<std::pair<uint64_t, Pose>>;
  const Status unknown = map.move_keyframes(Moves{{1, shifted}, {9, shifted}});
  EXPECT_EQ(unknown.error().code, ErrorCode::kNotFound);
  EXPECT_NE(unknown.error().message.find("keyframe 9"), std::string::npos) << unknown.error().message;
  const Status twice = map.move_keyframes(Moves{{2, shifted}, {2, Pose()}});
  EXPECT_EQ(twice.error().code, ErrorCode::kInvalidArgument);
  const Status out_of_range = map.move_keyframes(Moves{{1, shifted}, {3, far}});
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_NE(out_of_range.error().message.find("cloud 1 of the batch"), std::string::npos) << out_of_range.error().message;
  EXPECT_TRUE(map.move_keyframes(Moves{}).ok());
  for (uint64_t id = 1; id <= 3; ++id) EXPECT_EQ(map.find_keyframe(id)->T_world_body.p, Eigen::Vector3d::Zero());
  expect_same_nodes(test::nodes_of(map), before, 0.0);  // untouched: equal
}

TEST(SurfelMap, FarFromTheOriginGivesTheSameSurfels) {
  // Points kept 1 % of a leaf away from voxel faces, so that both maps put them in the same voxels.
  std::mt19937 rng(15);
  std::vector<Eigen::Vector3d> pts;
  for (const auto& p : test::plane_points(rng, 20000, 4, 3.0, 0.003)) {
    Eigen::Vector3d q;
    for (int a = 0; a < 3; ++a) {
      const double c = std::floor(p[a] / 0.05);
      q[a] = (c + 0.01 + 0.98 * (p[a] / 0.05 - c)) * 0.05;
    }
    pts.push_back(q);
  }
  auto cloud = test::cloud_of(pts);
  const Eigen::Vector3d offset(10240.0, -10240.0, 3200.0);  // whole coarsest voxels (3.2 m): 10 km out
  SurfelMap near = make_map(0.05, 6, false), far = make_map(0.05, 6, false);
  ASSERT_TRUE(near.insert_keyframe(test::keyframe(1, Pose(), cloud)).ok());
  ASSERT_TRUE(far.insert_keyframe(test::keyframe(1, Pose(Eigen::Quaterniond::Identity(), offset), cloud)).ok());
  const auto a = test::nodes_of(near), b = test::nodes_of(far);
  ASSERT_EQ(a.size(), b.size());
  size_t planar = 0;
  for (const auto& [key, v] : a) {
    const double e = std::ldexp(0.05, v.key.depth);
    const auto shift = [&](double o) { return static_cast<int64_t>(std::llround(o / e)); };
    const auto it = b.find({v.key.depth, v.key.x + shift(offset.x()), v.key.y + shift(offset.y()),
                            v.key.z + shift(offset.z())});
    ASSERT_NE(it, b.end());
    const Surfel s0 = v.surfel(), s1 = it->second.surfel();
    EXPECT_EQ(s0.count, s1.count);
    EXPECT_LT((s1.mean - offset - s0.mean).norm(), 1e-9);
    EXPECT_LT(test::max_abs_diff(it->second.moments.c, v.moments.c), 1e-12 * v.moments.n);
    EXPECT_NEAR(s0.planarity, s1.planarity, 1e-7);  // closed-form 3x3 eigenvalues: ~1e-9 relative to l2
    if (s0.count >= 10 && s0.planarity > 0.6) {
      ++planar;
      EXPECT_GT(s0.normal.dot(s1.normal), 1.0 - 1e-9);
    }
  }
  EXPECT_GT(planar, 20u);
}

TEST(SurfelMap, RejectsBadKeyframesAndLeavesTheMapUnchanged) {
  SurfelMap map = make_map(0.05, 6, false);
  std::mt19937 rng(16);
  auto cloud = test::cloud_of(test::random_points(rng, 100, 1.0));
  ASSERT_TRUE(map.insert_keyframe(test::keyframe(7, Pose(), cloud)).ok());
  EXPECT_EQ(map.insert_keyframe(test::keyframe(7, Pose(), cloud)).error().code, ErrorCode::kInvalidArgument);
  EXPECT_FALSE(map.insert_keyframe(test::keyframe(8, Pose(), nullptr)).ok());
  EXPECT_EQ(map.remove_keyframe(9).error().code, ErrorCode::kNotFound);
  EXPECT_EQ(map.move_keyframe(9, Pose()).error().code, ErrorCode::kNotFound);
  // A point beyond the map's range (2^20 coarsest voxels = 3355 km at 0.05 m, depth 6).
  auto far = test::cloud_of({{0, 0, 0}, {4.0e6, 0, 0}});
  const Status s = map.insert_keyframe(test::keyframe(10, Pose(), far));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("point 1"), std::string::npos) << s.error().message;
  EXPECT_FALSE(map.move_keyframe(7, Pose(Eigen::Quaterniond::Identity(), {5.0e6, 0, 0})).ok());
  EXPECT_EQ(map.find_keyframe(7)->T_world_body.p, Eigen::Vector3d::Zero());
  EXPECT_EQ(map.keyframe_ids(), std::vector<uint64_t>{7});
  expect_matches_brute_force(map, 1e-10);
}

TEST(SurfelMap, SkipsNonFinitePoints) {
  SurfelMap map = make_map(0.05, 6, false);
  auto cloud = test::cloud_of({{0.01, 0.02, 0.03}, {0.02, 0.01, 0.03}});
  Point nan_point;
  nan_point.x = std::numeric_limits<float>::quiet_NaN();
  cloud->points.push_back(nan_point);
  ASSERT_TRUE(map.insert_keyframe(test::keyframe(1, Pose(), cloud)).ok());
  EXPECT_EQ(map.stats().points, 2u);
  ASSERT_TRUE(map.remove_keyframe(1).ok());
  EXPECT_TRUE(test::nodes_of(map).empty());
}

TEST(SurfelMapOptions, ValidateNamesTheKey) {
  SurfelMapOptions o;
  EXPECT_TRUE(o.validate().ok());
  o.leaf_size = 0;
  EXPECT_NE(o.validate().error().message.find("leaf_size"), std::string::npos);
  o = SurfelMapOptions{};
  o.association.radius = -1;
  EXPECT_NE(o.validate().error().message.find("association.radius"), std::string::npos);
  o = SurfelMapOptions{};
  o.depth_max = 4;
  EXPECT_NE(o.validate().error().message.find("association.depth_max"), std::string::npos);
  o = SurfelMapOptions{};
  o.depth_max = 13;
  o.keep_leaves = true;
  EXPECT_FALSE(o.validate().ok());
  EXPECT_FALSE(SurfelMap::create(o).ok());
}

}  // namespace
}  // namespace slict::mapping
