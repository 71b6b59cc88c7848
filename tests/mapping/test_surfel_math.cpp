// eq. (3)-(5) against direct computation, and the surfel attributes against analytic planes.
#include <random>

#include <gtest/gtest.h>

#include "map_test_util.hpp"
#include "slict/mapping/surfel_math.hpp"

namespace slict::mapping {
namespace {

TEST(SurfelMath, MergeOfSubsetsEqualsDirectMoments) {
  std::mt19937 rng(1);
  const auto pts = test::random_points(rng, 500, 2.0);
  const Moments all = Moments::of_points(pts.data(), pts.size());
  // Merge in uneven pieces, then point by point (N_n = 1, C_n = 0).
  Moments pieces;
  size_t begin = 0;
  for (size_t len : {1u, 7u, 100u, 33u, 59u}) {
    merge_into(pieces, Moments::of_points(pts.data() + begin, len));
    begin += len;
  }
  for (; begin < pts.size(); ++begin) merge_into(pieces, Moments::of_point(pts[begin]));
  EXPECT_EQ(pieces.n, all.n);
  EXPECT_LT(test::max_abs_diff(pieces.s, all.s), 1e-11);
  EXPECT_LT(test::max_abs_diff(pieces.c, all.c), 1e-10);
}

TEST(SurfelMath, SubtractInvertsMerge) {
  std::mt19937 rng(2);
  const auto a = test::random_points(rng, 300, 1.0);
  const auto b = test::random_points(rng, 200, 1.0);
  Moments ma = Moments::of_points(a.data(), a.size());
  const Moments mb = Moments::of_points(b.data(), b.size());
  Moments m = ma;
  merge_into(m, mb);
  subtract_from(m, mb);
  EXPECT_EQ(m.n, ma.n);
  EXPECT_LT(test::max_abs_diff(m.s, ma.s), 1e-12);
  EXPECT_LT(test::max_abs_diff(m.c, ma.c), 1e-11);
  subtract_from(m, ma);
  EXPECT_EQ(m.n, 0);
  EXPECT_EQ(m.c, Eigen::Matrix3d::Zero());
}

TEST(SurfelMath, ReanchoringKeepsScatterAndShiftsSum) {
  std::mt19937 rng(3);
  auto pts = test::random_points(rng, 50, 1.0);
  const Moments m = Moments::of_points(pts.data(), pts.size());
  const Eigen::Vector3d shift(0.25, -0.5, 1.0);  // a_old - a_new
  for (auto& p : pts) p += shift;
  const Moments direct = Moments::of_points(pts.data(), pts.size());
  const Moments moved = m.reanchored(shift);
  EXPECT_LT(test::max_abs_diff(moved.s, direct.s), 1e-12);
  EXPECT_LT(test::max_abs_diff(moved.c, direct.c), 1e-12);
}

TEST(SurfelMath, PlaneGivesItsNormalAndPlanarityOne) {
  // Points on a square grid in the plane n^T x = 0: eigenvalues (0, s, s), rho = 2 s / 2 s = 1.
  const Eigen::Vector3d n = Eigen::Vector3d(1, 2, 3).normalized();
  const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
  std::vector<Eigen::Vector3d> pts;
  for (int i = -5; i <= 5; ++i) {
    for (int j = -5; j <= 5; ++j) pts.push_back(0.1 * i * a + 0.1 * j * b);
  }
  const Moments m = Moments::of_points(pts.data(), pts.size());
  const Eigen::Vector3d anchor(100, 200, 300);
  const Surfel s = surfel_from_moments(m, anchor, 3);
  EXPECT_NEAR(s.planarity, 1.0, 1e-12);
  EXPECT_NEAR(std::abs(s.normal.dot(n)), 1.0, 1e-12);
  EXPECT_GT(s.normal.z(), 0.0);  // canonical orientation
  EXPECT_LT((s.mean - anchor).norm(), 1e-12);
  EXPECT_NEAR(s.eigenvalues[0], 0.0, 1e-14);
  // Analytic: variance along a grid axis = sum_{i} (0.1 i)^2 * 11 / (N - 1), i = -5..5.
  const double var = 0.01 * 110.0 * 11.0 / 120.0;
  EXPECT_NEAR(s.eigenvalues[1], var, 1e-12);
  EXPECT_NEAR(s.eigenvalues[2], var, 1e-12);
  EXPECT_EQ(s.depth, 3);
  EXPECT_EQ(s.count, 121u);
}

TEST(SurfelMath, LineAndPointAreNotPlanar) {
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 20; ++i) line.push_back(Eigen::Vector3d(0.01 * i, 0, 0));
  const Surfel s = surfel_from_moments(Moments::of_points(line.data(), line.size()), Eigen::Vector3d::Zero(), 1);
  EXPECT_NEAR(s.planarity, 0.0, 1e-12);  // eigenvalues (0, 0, s)
  const Surfel one = surfel_from_moments(Moments::of_point(Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d::Zero(), 1);
  EXPECT_EQ(one.planarity, 0.0);
  EXPECT_EQ(one.mean, Eigen::Vector3d(1, 2, 3));
}

TEST(SurfelMath, CubeDistanceTouchingIsExact) {
  const Eigen::Vector3d lo(0, 0, 0), hi(0.5, 0.5, 0.5);
  EXPECT_EQ(cube_distance2(lo, hi, Eigen::Vector3d(0.25, 0.25, 0.25)), 0.0);
  EXPECT_EQ(cube_distance2(lo, hi, Eigen::Vector3d(0.75, 0.25, 0.25)), 0.0625);
  // corner at gaps (0.125, 0.25, 0.25): squared distance 0.140625 = 0.375^2
  EXPECT_EQ(cube_distance2(lo, hi, Eigen::Vector3d(-0.125, 0.75, -0.25)), 0.375 * 0.375);
}

}  // namespace
}  // namespace slict::mapping
