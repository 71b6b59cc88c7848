// The SE(3) pose graph on synthetic loops with known truth: two laps of a square with drift injected
// into the odometry edges and exact loop edges; a false loop edge down-weighted by the robust loss; the
// residual's convention against icp.hpp's perturbation; the gauge; bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <omp.h>

#include "sim_scene.hpp"
#include "slict/interfaces/lie.hpp"
#include "slict/loop/pose_graph.hpp"

namespace slict::loop {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr int kPerLap = 80;  // a 20 m x 20 m square, one keyframe per metre

/// Truth: two laps of the square, heading along the path (yaw turns 90 deg at each corner), with a
/// gentle height wave so the problem is not planar.
std::vector<Pose> square_truth() {
  std::vector<Pose> truth;
  for (int i = 0; i < 2 * kPerLap; ++i) {
    const int k = i % kPerLap;
    const int side = k / 20;
    const double s = k % 20;
    const double yaw = side * 90 * kDeg;
    Eigen::Vector3d p;
    switch (side) {
      case 0: p = {s, 0, 0}; break;
      case 1: p = {20, s, 0}; break;
      case 2: p = {20 - s, 20, 0}; break;
      default: p = {0, 20 - s, 0}; break;
    }
    p.z() = 0.3 * std::sin(2 * 3.14159265358979323846 * k / kPerLap);
    truth.push_back(test::yaw_pose(yaw, p));
  }
  return truth;
}

Matrix6d diagonal_information(double sigma_rot, double sigma_trans) {
  Vector6d d;
  d << Eigen::Vector3d::Constant(1 / (sigma_rot * sigma_rot)), Eigen::Vector3d::Constant(1 / (sigma_trans * sigma_trans));
  return d.asDiagonal();
}

struct Scenario {
  std::vector<Pose> truth;
  std::vector<Pose> odometry;  // chained drifted edges, from truth[0]
  PoseGraph graph;
};

/// Odometry edges = truth edges with a yaw bias of 0.1 deg per edge, a 1 % scale error and noise.
Scenario make_scenario() {
  Scenario s;
  s.truth = square_truth();
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  const PoseGraphOptions options;
  s.odometry.push_back(s.truth[0]);
  EXPECT_TRUE(s.graph.add_node(0, s.truth[0]).ok());
  for (size_t i = 1; i < s.truth.size(); ++i) {
    Pose edge = s.truth[i - 1].inverse() * s.truth[i];
    edge.p *= 1.01;
    Vector6d noise;
    noise << 0.02 * kDeg * n(rng), 0.02 * kDeg * n(rng), 0.1 * kDeg + 0.02 * kDeg * n(rng), 0.005 * n(rng),
        0.005 * n(rng), 0.005 * n(rng);
    edge = oplus(edge, noise);
    s.odometry.push_back(s.odometry.back() * edge);
    const auto id = static_cast<uint64_t>(i);
    EXPECT_TRUE(s.graph.add_node(id, s.odometry.back()).ok());
    EXPECT_TRUE(s.graph.add_odometry_edge(id - 1, id, edge, PoseGraph::odometry_information(edge, options)).ok());
  }
  return s;
}

/// Exact loop edges from lap 1 keyframe j to lap 2 keyframe j + kPerLap, every 5th keyframe.
void add_true_loops(Scenario& s) {
  for (int j = 0; j < kPerLap; j += 5) {
    const auto a = static_cast<size_t>(j);
    const size_t b = a + kPerLap;
    ASSERT_TRUE(s.graph.add_loop_edge(a, b, s.truth[a].inverse() * s.truth[b], diagonal_information(0.2 * kDeg, 0.02)).ok());
  }
}

double max_position_error(const std::vector<Pose>& truth, const std::vector<std::pair<uint64_t, Pose>>& poses) {
  double e = 0;
  for (const auto& [id, pose] : poses) e = std::max(e, (pose.p - truth[id].p).norm());
  return e;
}

double max_position_error(const std::vector<Pose>& truth, const std::vector<Pose>& poses) {
  double e = 0;
  for (size_t i = 0; i < poses.size(); ++i) e = std::max(e, (poses[i].p - truth[i].p).norm());
  return e;
}

TEST(PoseGraph, ExactLoopsRemoveMostOfTheDrift) {
  Scenario s = make_scenario();
  add_true_loops(s);
  const double drift = max_position_error(s.truth, s.odometry);
  auto result = s.graph.solve(PoseGraphOptions{});
  ASSERT_TRUE(result.ok()) << result.error().message;
  const double corrected = max_position_error(s.truth, result->poses);
  std::printf("square, 2 laps: drift %.3f m, corrected %.3f m, %d iterations, %.1f ms\n", drift, corrected,
              result->summary.iterations, result->summary.solve_seconds * 1e3);
  EXPECT_GT(drift, 2.0);
  EXPECT_LT(corrected, 0.1 * drift);
  EXPECT_TRUE(result->summary.converged) << result->summary.message;
  EXPECT_EQ(result->loops.size(), 16u);
  for (const LoopEdgeReport& r : result->loops) EXPECT_FALSE(r.outlier) << r.from << " -> " << r.to << " chi2 " << r.chi2;
  // The first pose is the gauge: held exactly.
  EXPECT_EQ(result->poses[0].second.p, s.truth[0].p);
  EXPECT_LT(result->poses[0].second.q.angularDistance(s.truth[0].q), 1e-15);
  // The stored estimates are not changed by solve().
  EXPECT_EQ(s.graph.estimates()[100].second.p, s.odometry[100].p);
}

TEST(PoseGraph, AFalseLoopEdgeIsDownWeightedByTheRobustLoss) {
  Scenario clean = make_scenario();
  add_true_loops(clean);
  auto reference = clean.graph.solve(PoseGraphOptions{});
  ASSERT_TRUE(reference.ok());

  // The false loop: keyframe 130 (lap 2) claimed to be 3 m and 10 deg away from where it truly is
  // relative to keyframe 50 (a perceptual alias).
  auto with_false_loop = [&](RobustKernel kernel) {
    Scenario s = make_scenario();
    add_true_loops(s);
    const Pose wrong = s.truth[50].inverse() * s.truth[130] * test::yaw_pose(10 * kDeg, {3.0, -1.0, 0.0});
    EXPECT_TRUE(s.graph.add_loop_edge(50, 130, wrong, diagonal_information(0.2 * kDeg, 0.02)).ok());
    PoseGraphOptions options;
    options.loop_kernel = kernel;
    auto r = s.graph.solve(options);
    EXPECT_TRUE(r.ok());
    return std::move(r).value();
  };
  const PoseGraphResult robust = with_false_loop(RobustKernel::kCauchy);
  const PoseGraphResult plain = with_false_loop(RobustKernel::kNone);
  const double drift = max_position_error(clean.truth, clean.odometry);
  const double e_reference = max_position_error(clean.truth, reference->poses);
  const double e_robust = max_position_error(clean.truth, robust.poses);
  const double e_plain = max_position_error(clean.truth, plain.poses);
  std::printf("false loop: drift %.3f m; corrected without it %.3f m, with it (Cauchy) %.3f m, (no kernel) %.3f m\n",
              drift, e_reference, e_robust, e_plain);
  const LoopEdgeReport& bad = robust.loops.back();
  EXPECT_EQ(bad.from, 50u);
  EXPECT_TRUE(bad.outlier);
  EXPECT_LT(bad.weight, 0.05);
  for (size_t i = 0; i + 1 < robust.loops.size(); ++i) EXPECT_FALSE(robust.loops[i].outlier);
  EXPECT_LT(e_robust, 0.1 * drift);
  EXPECT_LT(e_robust, e_reference + 0.05);
  EXPECT_GT(e_plain, 2 * e_robust);  // without the robust loss the false loop bends the trajectory
}

TEST(PoseGraph, OdometryOnlyKeepsTheChain) {
  Scenario s = make_scenario();
  auto result = s.graph.solve(PoseGraphOptions{});
  ASSERT_TRUE(result.ok());
  for (size_t i = 0; i < s.odometry.size(); ++i) {
    EXPECT_LT((result->poses[i].second.p - s.odometry[i].p).norm(), 1e-6) << i;
  }
}

TEST(PoseGraph, TheCallersOpenMpSettingIsRestoredAfterASolve) {
  // With num_threads 1 the solve runs CHOLMOD's OpenMP regions on the calling thread (max-active-levels 0 while
  // it runs, pose_graph.cpp) and leaves the caller's setting as it found it; other thread counts leave it alone.
  Scenario s = make_scenario();
  add_true_loops(s);
  const int before = omp_get_max_active_levels();
  for (const int levels : {1, 3, 0}) {
    omp_set_max_active_levels(levels);
    for (const int threads : {1, 2}) {
      PoseGraphOptions options;
      options.num_threads = threads;
      ASSERT_TRUE(s.graph.solve(options).ok());
      EXPECT_EQ(omp_get_max_active_levels(), std::min(levels, omp_get_supported_active_levels()))
          << "levels " << levels << ", threads " << threads;
    }
  }
  omp_set_max_active_levels(before);
}

TEST(PoseGraph, ResidualIsThePerturbationOfTheMeasurement) {
  // r(T_from, T_from * (Z (+) delta)) = delta to first order, in icp.hpp's [phi; rho] convention.
  const Pose from = test::yaw_pose(0.4, {1, -2, 0.5});
  const Pose Z = test::yaw_pose(-0.2, {3, 1, 0.2});
  PoseGraphEdge edge;
  edge.T_from_to = Z;
  Vector6d delta;
  delta << 1e-4, -2e-4, 3e-4, 2e-4, -1e-4, 5e-5;
  const Vector6d r = PoseGraph::residual(edge, from, from * oplus(Z, delta));
  EXPECT_LT((r - delta).norm(), 1e-12);
  EXPECT_LT(PoseGraph::residual(edge, from, from * Z).norm(), 1e-12);
}

TEST(PoseGraph, InformationHelpers) {
  PoseGraphOptions o;
  const Matrix6d info = PoseGraph::odometry_information(test::yaw_pose(0, {2, 0, 0}), o);
  const double sigma_t = o.odometry_sigma_translation + 2 * o.odometry_sigma_translation_per_m;
  EXPECT_NEAR(info(3, 3), 1 / (sigma_t * sigma_t), 1e-9);
  const double sigma_r = (o.odometry_sigma_rotation_deg + 2 * o.odometry_sigma_rotation_deg_per_m) * kDeg;
  EXPECT_NEAR(info(0, 0), 1 / (sigma_r * sigma_r), 1e-6);
  Matrix6d big = Matrix6d::Identity() * 1e8;
  big(5, 5) = 0.0;  // a degenerate direction stays degenerate
  const Matrix6d c = PoseGraph::clamp_information(big, 0.01);
  EXPECT_NEAR(c(0, 0), 1e4, 1e-6);
  EXPECT_NEAR(c(5, 5), 0.0, 1e-9);
  // Separate floors: 0.001 rad for rotation, 0.01 m for translation. A diagonal information is clamped per
  // axis; the same floors in both give the single-floor clamp.
  Matrix6d diag = Matrix6d::Zero();
  diag.diagonal() << 1e8, 1e5, 1e8, 1e8, 50.0, 1e8;
  const Matrix6d two = PoseGraph::clamp_information(diag, 0.001, 0.01);
  const Vector6d expected = (Vector6d() << 1e6, 1e5, 1e6, 1e4, 50.0, 1e4).finished();
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(two(i, i), expected(i), 1e-6 * expected(i)) << i;
  EXPECT_LT((two - two.diagonal().asDiagonal().toDenseMatrix()).norm(), 1e-6);
  Matrix6d coupled = big;
  coupled(0, 3) = coupled(3, 0) = 5e7;
  EXPECT_LT((PoseGraph::clamp_information(coupled, 0.01, 0.01) - PoseGraph::clamp_information(coupled, 0.01)).norm(), 1e-6);
  // loop_information: rotation_sigma_floor_deg 0 is the single floor.
  PoseGraphOptions single;
  EXPECT_LT((PoseGraph::loop_information(coupled, single) - PoseGraph::clamp_information(coupled, single.loop_sigma_floor)).norm(), 1e-9);
  single.loop_rotation_sigma_floor_deg = 0.001 / kDeg;
  single.loop_sigma_floor = 0.01;
  EXPECT_LT((PoseGraph::loop_information(diag, single) - two).norm(), 1e-6);
}

TEST(PoseGraph, BadInputIsAnError) {
  PoseGraph g;
  ASSERT_TRUE(g.add_node(1, Pose()).ok());
  EXPECT_FALSE(g.add_node(1, Pose()).ok());
  EXPECT_FALSE(g.add_odometry_edge(1, 2, Pose(), Matrix6d::Identity()).ok());
  EXPECT_FALSE(g.add_loop_edge(1, 1, Pose(), Matrix6d::Identity()).ok());
  ASSERT_TRUE(g.add_node(2, Pose()).ok());
  Matrix6d nan = Matrix6d::Identity();
  nan(0, 0) = std::nan("");
  EXPECT_FALSE(g.add_loop_edge(1, 2, Pose(), nan).ok());
  EXPECT_FALSE(g.set_estimate(7, Pose()).ok());
  PoseGraphOptions o;
  o.max_iterations = 0;
  EXPECT_FALSE(g.solve(o).ok());
}

}  // namespace
}  // namespace slict::loop
