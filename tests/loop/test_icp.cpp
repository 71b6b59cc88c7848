// Point-to-plane ICP on simulated scan pairs with known truth (analytic scenes sampled like a lidar):
// accuracy, the convergence basin, failure reporting, degenerate geometry and the information matrix.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>

#include <Eigen/Eigenvalues>

#include "sim_scene.hpp"
#include "slict/interfaces/lie.hpp"
#include "slict/loop/acceptance.hpp"
#include "slict/loop/icp.hpp"

namespace slict::loop {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Pair {
  Points source;  // source frame
  Points target;  // target frame
  Pose T_target_source;
};

/// Two scans of `scene` 1.2 m and 4 deg apart (different samplings of the same surfaces), with 1 cm noise.
Pair make_pair(const test::Scene& scene, const Pose& T_world_target, const Pose& T_target_source) {
  test::LidarModel lidar;
  lidar.range_noise = 0.01;
  Pair p;
  p.T_target_source = T_target_source;
  p.target = test::scan(scene, T_world_target, lidar, 7);
  p.source = test::scan(scene, T_world_target * T_target_source, lidar, 11);
  return p;
}

Pair courtyard_pair() {
  const Pose T_world_target = test::yaw_pose(0.3, {1.0, -2.0, 1.5});
  const Pose T_target_source(Eigen::Quaterniond(Eigen::AngleAxisd(4 * kDeg, Eigen::Vector3d(0.1, 0.2, 1).normalized())),
                             Eigen::Vector3d(1.2, 0.5, 0.05));
  return make_pair(test::courtyard(), T_world_target, T_target_source);
}

IcpTarget build_target(const Points& target, const IcpOptions& options) {
  auto t = IcpTarget::build(voxel_downsample(target, 0.1), options);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().message);
  return std::move(t).value();
}

TEST(Icp, RecoversAKnownTransformWithinOneCentimetreAndATenthOfADegree) {
  const Pair pair = courtyard_pair();
  const IcpOptions options;
  const IcpTarget target = build_target(pair.target, options);
  EXPECT_GT(target.planar_count(), target.size() / 2);
  // Guess: 0.4 m and 3 deg off the truth.
  const Pose guess = pair.T_target_source * test::yaw_pose(3 * kDeg, {0.3, -0.25, 0.1});
  auto result = register_point_to_plane(pair.source, target, guess, options);
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_TRUE(result->converged) << result->message;
  const double dt = test::translation_error(result->T_target_source, pair.T_target_source);
  const double dr = test::rotation_error_deg(result->T_target_source, pair.T_target_source);
  std::printf("simulated pair: error %.4f m, %.4f deg, %d iterations, inliers %.3f, fitness %.4f m\n", dt, dr,
              result->iterations, result->inlier_ratio, result->fitness);
  EXPECT_LT(dt, 0.01);
  EXPECT_LT(dr, 0.1);
  EXPECT_GT(result->inlier_ratio, 0.6);  // the source sees some surfaces the target does not
  EXPECT_LT(result->fitness, 0.03);  // 1 cm range noise plus the target's sampling
  // The information is symmetric positive definite in the perturbation of icp.hpp.
  const Matrix6d& info = result->information;
  EXPECT_LT((info - info.transpose()).norm(), 1e-6 * info.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix6d>(info).eigenvalues()[0], 0.0);
}

TEST(Icp, NormalsComputedOnDemandGiveTheResultOfAllNormalsUpFront) {
  const Pair pair = courtyard_pair();
  const IcpOptions options;
  const IcpTarget lazy = build_target(pair.target, options);
  const IcpTarget eager = build_target(pair.target, options);
  const size_t planar = eager.planar_count();  // computes every normal of `eager`
  const Pose guess = pair.T_target_source * test::yaw_pose(3 * kDeg, {0.3, -0.25, 0.1});
  auto a = register_point_to_plane(pair.source, lazy, guess, options);
  auto b = register_point_to_plane(pair.source, eager, guess, options);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->iterations, b->iterations);
  EXPECT_EQ(a->inliers, b->inliers);
  EXPECT_EQ((a->T_target_source.p - b->T_target_source.p).norm(), 0.0);
  EXPECT_EQ(a->T_target_source.q.coeffs(), b->T_target_source.q.coeffs());
  EXPECT_EQ(a->information, b->information);
  // Every normal the lazy target computed is the eager one, and afterwards the two agree everywhere.
  EXPECT_EQ(lazy.planar_count(), planar);
  const Points& ln = lazy.normals();
  const Points& en = eager.normals();
  for (size_t j = 0; j < lazy.size(); ++j) ASSERT_EQ(ln[j], en[j]) << j;
}

TEST(Icp, NearestIsTheBruteForceNearestWithAndWithoutHints) {
  // A grid target (spacing 0.1 m) makes exact ties: a query at a cell's centre has 8 equally near points,
  // one on a face 2. Every answer must be a nearest point within the bound, and the same index whatever
  // the hint (none, the answer itself, a far point, a neighbour).
  Points grid;
  for (int x = 0; x < 20; ++x)
    for (int y = 0; y < 20; ++y)
      for (int z = 0; z < 5; ++z) grid.emplace_back(0.1 * x, 0.1 * y, 0.1 * z);
  IcpOptions options;
  options.normal_neighbours = 5;
  const IcpTarget target = build_target(grid, options);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 2.3);
  std::uniform_int_distribution<size_t> any(0, grid.size() - 1);
  int found = 0, ties = 0;
  for (int k = 0; k < 3000; ++k) {
    Eigen::Vector3d q(u(rng), u(rng), 0.5 * u(rng));
    if (k % 3 == 0) q = 0.1 * (q / 0.1).array().floor().matrix() + Eigen::Vector3d::Constant(0.05);  // a centre
    if (k % 3 == 1) q = 0.1 * (q / 0.1).array().round().matrix() + Eigen::Vector3d(0.05, 0, 0);     // a face
    const double max_distance = k % 2 == 0 ? 0.3 : 0.07;
    double best = std::numeric_limits<double>::infinity();
    int at_best = 0;
    for (const auto& g : grid) {
      const double d = (g - q).norm();
      if (d < best - 1e-12) {
        best = d;
        at_best = 1;
      } else if (std::abs(d - best) <= 1e-12) {
        ++at_best;
      }
    }
    size_t plain = SIZE_MAX;
    const bool ok = target.nearest(q, max_distance, plain);
    ASSERT_EQ(ok, best <= max_distance) << k;
    if (!ok) continue;
    ++found;
    if (at_best > 1) ++ties;
    ASSERT_NEAR((grid[plain] - q).norm(), best, 1e-12) << k;
    for (const size_t hint : {plain, any(rng), (plain + 1) % grid.size(), size_t{SIZE_MAX}}) {
      size_t hinted = SIZE_MAX;
      ASSERT_TRUE(target.nearest(q, max_distance, hinted, hint)) << k;
      ASSERT_EQ(hinted, plain) << k << " hint " << hint;
    }
  }
  EXPECT_GT(found, 1000);
  EXPECT_GT(ties, 500);
}

TEST(Icp, ConvergenceBasin) {
  // Stated basin: initial guesses up to 2 m off in any horizontal direction combined with up to 20 deg
  // of yaw converge to the truth (< 1 cm, < 0.1 deg) with the default schedule (2 m -> 0.25 m). (A finer
  // sweep on this scene: every guess within 2.5 m and 20 deg converges; failures start at 3 m or 30 deg.)
  const Pair pair = courtyard_pair();
  const IcpOptions options;
  const IcpTarget target = build_target(pair.target, options);
  int runs = 0;
  for (double offset : {0.5, 1.0, 2.0}) {
    for (int dir = 0; dir < 8; dir += 3) {  // three directions per radius
      for (double yaw_deg : {-20.0, 0.0, 20.0}) {
        const double a = dir * 45.0 * kDeg;
        const Pose delta = test::yaw_pose(yaw_deg * kDeg, {offset * std::cos(a), offset * std::sin(a), 0.0});
        const Pose guess = pair.T_target_source * delta;
        auto result = register_point_to_plane(pair.source, target, guess, options);
        ASSERT_TRUE(result.ok());
        const double dt = test::translation_error(result->T_target_source, pair.T_target_source);
        const double dr = test::rotation_error_deg(result->T_target_source, pair.T_target_source);
        EXPECT_TRUE(result->converged && dt < 0.01 && dr < 0.1)
            << "offset " << offset << " m dir " << dir * 45 << " deg yaw " << yaw_deg << " deg: error " << dt
            << " m " << dr << " deg, converged " << result->converged;
        ++runs;
      }
    }
  }
  EXPECT_EQ(runs, 27);
}

TEST(Icp, FarOutsideTheBasinIsNotAcceptedAsTheTruth) {
  // 8 m off: ICP may converge to some wrong local minimum, but the acceptance test (agreement with the
  // odometry guess) must then reject it; it must never report the truth-quality fit at the wrong place.
  const Pair pair = courtyard_pair();
  const IcpOptions options;
  const IcpTarget target = build_target(pair.target, options);
  const Pose guess = pair.T_target_source * test::yaw_pose(40 * kDeg, {8.0, -5.0, 0.0});
  auto result = register_point_to_plane(pair.source, target, guess, options);
  ASSERT_TRUE(result.ok());
  const double dt = test::translation_error(result->T_target_source, pair.T_target_source);
  if (dt > 0.05) {
    AcceptanceOptions acceptance;
    EXPECT_FALSE(acceptance_failure(*result, guess, 0.0, acceptance).empty() &&
                 acceptance_failure(*result, pair.T_target_source, 0.0, acceptance).empty());
  }
}

TEST(Icp, DegenerateCorridorIsFlaggedByTheObservabilityCheck) {
  const Pose T_world_target = test::yaw_pose(0.0, {0.0, 0.0, 1.2});
  const Pose T_target_source = test::yaw_pose(2 * kDeg, {0.8, 0.1, 0.0});
  const Pair pair = make_pair(test::corridor(), T_world_target, T_target_source);
  const IcpOptions options;
  const IcpTarget target = build_target(pair.target, options);
  auto result = register_point_to_plane(pair.source, target, T_target_source, options);
  ASSERT_TRUE(result.ok());
  // The translation block's weakest direction is the corridor axis (x of the source frame, ~x here).
  const Eigen::Matrix3d block = result->information.bottomRightCorner<3, 3>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(block);
  EXPECT_GT(std::abs(eig.eigenvectors().col(0).x()), 0.99);
  EXPECT_LT(translation_observability(result->information), 0.01);
  const std::string why = acceptance_failure(*result, T_target_source, 0.0, AcceptanceOptions{});
  EXPECT_NE(why.find("observability"), std::string::npos) << why;
}

TEST(Icp, FailuresAreReportedNotThrown) {
  const Pair pair = courtyard_pair();
  IcpOptions options;
  const IcpTarget target = build_target(pair.target, options);
  // Empty source: an argument error.
  EXPECT_FALSE(register_point_to_plane({}, target, Pose(), options).ok());
  // No overlap (source moved 500 m away): too few correspondences, converged = false with a message.
  auto far = register_point_to_plane(pair.source, target, test::yaw_pose(0, {500, 0, 0}), options);
  ASSERT_TRUE(far.ok());
  EXPECT_FALSE(far->converged);
  EXPECT_NE(far->message.find("correspondences"), std::string::npos) << far->message;
  // A target too small for the PCA, and invalid options, are errors.
  EXPECT_FALSE(IcpTarget::build(Points(5, Eigen::Vector3d::Zero()), options).ok());
  options.correspondence_distances = {0.5, 1.0};
  auto bad = IcpTarget::build(pair.target, options);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("correspondence_distances"), std::string::npos);
}

TEST(Icp, RobustKernelsAllConvergeOnTheSimulatedPair) {
  const Pair pair = courtyard_pair();
  for (RobustKernel k : {RobustKernel::kNone, RobustKernel::kHuber, RobustKernel::kCauchy, RobustKernel::kGemanMcClure}) {
    IcpOptions options;
    options.kernel = k;
    const IcpTarget target = build_target(pair.target, options);
    const Pose guess = pair.T_target_source * test::yaw_pose(2 * kDeg, {0.3, 0.2, 0.0});
    auto result = register_point_to_plane(pair.source, target, guess, options);
    ASSERT_TRUE(result.ok());
    EXPECT_LT(test::translation_error(result->T_target_source, pair.T_target_source), 0.01) << static_cast<int>(k);
    EXPECT_LT(test::rotation_error_deg(result->T_target_source, pair.T_target_source), 0.1) << static_cast<int>(k);
  }
}

TEST(Icp, OplusIsTheRightPerturbation) {
  const Pose T = test::yaw_pose(0.7, {1, 2, 3});
  Vector6d d;
  d << 0.01, -0.02, 0.03, 0.1, 0.2, -0.3;
  const Pose U = oplus(T, d);
  const Pose rel = T.inverse() * U;
  EXPECT_LT((lie::log_quat(rel.q) - d.head<3>()).norm(), 1e-12);
  EXPECT_LT((rel.p - d.tail<3>()).norm(), 1e-12);
}

TEST(Icp, VoxelDownsampleKeepsOneCentroidPerVoxel) {
  Points pts{{0.01, 0.01, 0.01}, {0.03, 0.05, 0.07}, {0.51, 0.0, 0.0}, {-0.01, 0, 0}};
  const Points out = voxel_downsample(pts, 0.1);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_LT((out[0] - Eigen::Vector3d(0.02, 0.03, 0.04)).norm(), 1e-12);
  EXPECT_LT((out[1] - pts[2]).norm(), 1e-12);
  EXPECT_LT((out[2] - pts[3]).norm(), 1e-12);  // negative coordinates fall in their own voxel
  EXPECT_EQ(voxel_downsample(pts, 0.0).size(), pts.size());
}

}  // namespace
}  // namespace slict::loop
