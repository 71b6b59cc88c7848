// How loop-closure corrections reach the odometry (odometry/world_correction.hpp): the prior rewritten for
// a change of world frame takes at G(x) the value it took at x, the yaw-and-translation shift keeps gravity
// and the reference keyframe's position, and keyframe moves are all-or-nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "slict/interfaces/lie.hpp"
#include "slict/odometry/factors.hpp"
#include "slict/odometry/world_correction.hpp"

namespace slict::odometry {
namespace {

constexpr double kDeg = M_PI / 180.0;

Pose yaw_pose(double yaw, const Eigen::Vector3d& p) {
  return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())), p);
}

NavState random_state(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  NavState x;
  x.q_world_body = lie::exp_quat(Eigen::Vector3d(n(rng), n(rng), n(rng)));
  x.p_world_body = 20.0 * Eigen::Vector3d(n(rng), n(rng), n(rng));
  x.v_world = 3.0 * Eigen::Vector3d(n(rng), n(rng), n(rng));
  x.bias_gyro = 1e-3 * Eigen::Vector3d(n(rng), n(rng), n(rng));
  x.bias_accel = 1e-2 * Eigen::Vector3d(n(rng), n(rng), n(rng));
  return x;
}

/// Two states' blocks and a dense random prior on them, linearised at `x0`.
struct PriorCase {
  double pose[2][7], sb[2][9];
  std::shared_ptr<Prior> prior = std::make_shared<Prior>();

  PriorCase(const NavState x0[2], std::mt19937& rng) {
    for (int i = 0; i < 2; ++i) {
      to_blocks(x0[i], pose[i], sb[i]);
      prior->blocks.push_back(PriorBlock{pose[i], BlockKind::kPose, 7, std::vector<double>(pose[i], pose[i] + 7)});
      prior->blocks.push_back(PriorBlock{sb[i], BlockKind::kEuclidean, 9, std::vector<double>(sb[i], sb[i] + 9)});
    }
    std::normal_distribution<double> n(0.0, 1.0);
    prior->J = Eigen::MatrixXd::NullaryExpr(30, 30, [&] { return n(rng); });
    prior->r0 = Eigen::VectorXd::NullaryExpr(30, [&] { return n(rng); });
  }
  void set(const NavState x[2]) {
    for (int i = 0; i < 2; ++i) to_blocks(x[i], pose[i], sb[i]);
  }
  Eigen::VectorXd residual() const {
    PriorFactor f(prior);
    const double* params[4] = {pose[0], sb[0], pose[1], sb[1]};
    Eigen::VectorXd r(30);
    EXPECT_TRUE(f.Evaluate(params, r.data(), nullptr));
    return r;
  }
};

void expect_prior_invariant(const Pose& G) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const NavState x0[2] = {random_state(rng), random_state(rng)};
  PriorCase c(x0, rng);
  for (int trial = 0; trial < 5; ++trial) {
    // A state near the linearisation point (the prior is used there), and its image under G.
    NavState x[2], gx[2];
    for (int i = 0; i < 2; ++i) {
      x[i] = x0[i];
      x[i].q_world_body = x0[i].q_world_body * lie::exp_quat(0.05 * Eigen::Vector3d(n(rng), n(rng), n(rng)));
      x[i].p_world_body += 0.3 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      x[i].v_world += 0.2 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      x[i].bias_accel += 0.01 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      gx[i] = shifted_state(x[i], G);
    }
    PriorCase shifted = c;
    shifted.prior = std::make_shared<Prior>(*c.prior);
    for (size_t b = 0; b < 4; ++b) shifted.prior->blocks[b].block = b % 2 == 0 ? shifted.pose[b / 2] : shifted.sb[b / 2];
    ASSERT_TRUE(shift_prior(*shifted.prior, G).ok());
    c.set(x);
    shifted.set(gx);
    const Eigen::VectorXd r = c.residual(), r_shifted = shifted.residual();
    EXPECT_LT((r - r_shifted).norm(), 1e-9 * (1.0 + r.norm())) << "trial " << trial;
    EXPECT_GT(r.norm(), 1.0);  // not a vacuous comparison
  }
}

TEST(OdometryCorrection, ShiftedPriorTakesTheSameValueAtTheShiftedStates) {
  expect_prior_invariant(yaw_pose(0.3, {4.0, -2.0, 0.5}));
  // Exact for any rigid change, tilted too (gravity consistency is the caller's choice).
  expect_prior_invariant(Pose(lie::exp_quat(Eigen::Vector3d(0.2, -0.4, 1.1)), Eigen::Vector3d(-30.0, 12.0, 3.0)));
}

TEST(OdometryCorrection, ShiftingAPriorOfForeignBlocksIsAnError) {
  double block[4] = {0, 0, 0, 0};
  Prior prior;
  prior.blocks.push_back(PriorBlock{block, BlockKind::kEuclidean, 4, std::vector<double>(block, block + 4)});
  prior.J = Eigen::MatrixXd::Identity(4, 4);
  prior.r0 = Eigen::VectorXd::Zero(4);
  EXPECT_FALSE(shift_prior(prior, yaw_pose(0.1, {1, 0, 0})).ok());
  EXPECT_EQ(prior.J, Eigen::MatrixXd::Identity(4, 4));
}

TEST(OdometryCorrection, AGravityTiltTurnsWithAYawShiftAndItsPriorTakesTheSameValue) {
  // The estimator's gravity tilt block (factors.hpp): after a change about z, gravity from the shifted tilt is
  // the old gravity turned by G, and the shifted prior on the tilt takes the same value at the shifted tilt.
  const Pose G = yaw_pose(0.7, {3.0, -1.0, 0.2});
  double tilt0[2] = {0.01, -0.02};
  Prior prior;
  prior.blocks.push_back(PriorBlock{tilt0, BlockKind::kEuclidean, 2, std::vector<double>(tilt0, tilt0 + 2)});
  prior.J = (Eigen::MatrixXd(2, 2) << 30.0, 4.0, -2.0, 50.0).finished();
  prior.r0 = Eigen::Vector2d(0.3, -0.1);
  Prior shifted = prior;
  ASSERT_TRUE(shift_prior(shifted, G).ok());
  double tilt[2] = {0.013, -0.024};
  double moved[2] = {tilt[0], tilt[1]};
  shift_tilt(moved, G);
  const Eigen::Vector3d g = gravity_from_tilt(tilt, 9.81), g_moved = gravity_from_tilt(moved, 9.81);
  EXPECT_LT((g_moved - G.R() * g).norm(), 1e-12);
  EXPECT_GT((g_moved - g).norm(), 1e-3);  // the tilt did turn
  const auto value = [](const Prior& p, const double* x) {
    const Eigen::Vector2d dx(x[0] - p.blocks[0].x0[0], x[1] - p.blocks[0].x0[1]);
    return Eigen::VectorXd(p.r0 + p.J * dx);
  };
  EXPECT_LT((value(prior, tilt) - value(shifted, moved)).norm(), 1e-12);
  EXPECT_GT(value(prior, tilt).norm(), 0.1);
}

TEST(OdometryCorrection, YawShiftKeepsGravityAndTheReferencePosition) {
  const Pose before = Pose(lie::exp_quat(Eigen::Vector3d(0.02, -0.01, 0.7)), Eigen::Vector3d(40.0, 25.0, 1.8));
  // A correction with 3 deg of yaw and 0.5 deg of tilt, about a point far from the origin.
  const Pose C = Pose(lie::exp_quat(Eigen::Vector3d(0.5 * kDeg, 0.0, 3.0 * kDeg)), Eigen::Vector3d(0.4, -0.3, 0.05));
  const Pose after = C * before;
  const Pose G = world_shift(before, after, WindowShift::kYawTranslation);
  EXPECT_LT((G.q * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);  // gravity stays
  EXPECT_LT(((G * before).p - after.p).norm(), 1e-9);
  const double yaw = 2.0 * std::atan2(G.q.z(), G.q.w());
  EXPECT_NEAR(yaw, 3.0 * kDeg, 0.05 * kDeg);
  const Pose full = world_shift(before, after, WindowShift::kFull);
  EXPECT_LT(((full * before).p - after.p).norm(), 1e-9);
  EXPECT_LT((full * before).q.angularDistance(after.q), 1e-12);
  // For a pure yaw correction the two agree.
  const Pose yaw_only = yaw_pose(0.1, {1.0, 2.0, 0.0}) * before;
  const Pose a = world_shift(before, yaw_only, WindowShift::kYawTranslation);
  const Pose b = world_shift(before, yaw_only, WindowShift::kFull);
  EXPECT_LT((a.p - b.p).norm(), 1e-9);
  EXPECT_LT(a.q.angularDistance(b.q), 1e-12);
}

TEST(OdometryCorrection, ShiftedStateRotatesVelocityAndKeepsBiases) {
  std::mt19937 rng(3);
  const NavState x = random_state(rng);
  const Pose G = yaw_pose(0.5, {1.0, 2.0, 3.0});
  const NavState y = shifted_state(x, G);
  EXPECT_LT((y.T_world_body().p - (G * x.T_world_body()).p).norm(), 1e-12);
  EXPECT_LT((y.v_world - G.q * x.v_world).norm(), 1e-12);
  EXPECT_EQ(y.bias_gyro, x.bias_gyro);
  EXPECT_EQ(y.bias_accel, x.bias_accel);
  EXPECT_EQ(y.stamp, x.stamp);
}

std::shared_ptr<const PointCloud> plane_cloud(int seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<float> u(-5.0f, 5.0f);
  auto cloud = std::make_shared<PointCloud>();
  for (int i = 0; i < 500; ++i) {
    Point p;
    p.x = u(rng);
    p.y = u(rng);
    p.z = i % 2 == 0 ? -1.5f : 0.2f * u(rng);
    cloud->points.push_back(p);
  }
  return cloud;
}

TEST(OdometryCorrection, KeyframeMovesAreAllOrNothing) {
  auto map = mapping::SurfelMap::create(mapping::SurfelMapOptions{});
  ASSERT_TRUE(map.ok());
  std::vector<Keyframe> keyframes;
  for (int i = 0; i < 3; ++i) {
    keyframes.push_back(Keyframe{static_cast<uint64_t>(i), Time::from_ns(i), yaw_pose(0.1 * i, {2.0 * i, 0, 0}), plane_cloud(i)});
    ASSERT_TRUE(map->insert_keyframe(keyframes.back()).ok());
  }
  const auto points = map->stats().points;
  CorrectionOutcome out;
  Pose before, after;
  const std::vector<Keyframe> original = keyframes;
  const auto expect_unchanged = [&] {
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d& p = original[static_cast<size_t>(i)].T_world_body.p;
      EXPECT_EQ((keyframes[static_cast<size_t>(i)].T_world_body.p - p).norm(), 0.0);
      EXPECT_EQ((map->find_keyframe(static_cast<uint64_t>(i))->T_world_body.p - p).norm(), 0.0);
    }
    EXPECT_EQ(map->stats().points, points);
  };
  const Pose moved = yaw_pose(0.0, {0.0, 0.5, 0.0});
  EXPECT_FALSE(move_keyframes({{0, moved}, {7, moved}}, {}, *map, keyframes, out, before, after).ok());
  expect_unchanged();
  EXPECT_FALSE(move_keyframes({{1, moved}, {1, moved}}, {}, *map, keyframes, out, before, after).ok());
  expect_unchanged();
  Pose nan = moved;
  nan.p.x() = std::nan("");
  EXPECT_FALSE(move_keyframes({{0, moved}, {1, nan}}, {}, *map, keyframes, out, before, after).ok());
  expect_unchanged();
  // Beyond the map's range: refused by the map after keyframe 0 already moved, which is moved back.
  const Pose far = yaw_pose(0.0, {1e9, 0.0, 0.0});
  EXPECT_FALSE(move_keyframes({{0, moved}, {2, far}}, {}, *map, keyframes, out, before, after).ok());
  expect_unchanged();

  // Below the bounds a keyframe stays; the newest moved one is the reference.
  CorrectionOptions bounds;
  bounds.min_translation = 0.01;
  bounds.min_rotation_deg = 0.1;
  const Pose tiny = Pose(keyframes[2].T_world_body.q, keyframes[2].T_world_body.p + Eigen::Vector3d(0.005, 0, 0));
  const Pose big = Pose(keyframes[1].T_world_body.q, keyframes[1].T_world_body.p + Eigen::Vector3d(0, 0.2, 0));
  ASSERT_TRUE(move_keyframes({{1, big}, {2, tiny}}, bounds, *map, keyframes, out, before, after).ok());
  EXPECT_EQ(out.keyframes_moved, 1u);
  EXPECT_EQ(out.keyframes_unchanged, 1u);
  ASSERT_TRUE(out.reference_id.has_value());
  EXPECT_EQ(*out.reference_id, 1u);
  EXPECT_NEAR(out.max_translation, 0.2, 1e-12);
  EXPECT_LT((after.p - big.p).norm(), 1e-15);
  EXPECT_LT((keyframes[1].T_world_body.p - big.p).norm(), 1e-15);
  EXPECT_LT((map->find_keyframe(1)->T_world_body.p - big.p).norm(), 1e-15);
  EXPECT_LT((keyframes[2].T_world_body.p - original[2].T_world_body.p).norm(), 1e-15);
  EXPECT_EQ(map->stats().points, points);
}

}  // namespace
}  // namespace slict::odometry
