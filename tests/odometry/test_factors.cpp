// Analytic Jacobians of the IMU and point-to-surfel factors against central differences through
// PoseManifold::Plus, and residuals that vanish at the truth.
#include <gtest/gtest.h>

#include <random>

#include <ceres/loss_function.h>

#include "analytic_motion.hpp"
#include "slict/interfaces/lie.hpp"
#include "slict/odometry/factors.hpp"

namespace slict::odometry {
namespace {

using test::AnalyticMotion;

Time at(double t) { return Time::from_ns(static_cast<int64_t>(std::llround(t * 1e9))); }

/// Compares a cost function's Jacobians (local coordinates: first tangent-size columns) with central
/// differences through each block's Plus.
void check_jacobians(const ceres::CostFunction& f, std::vector<std::vector<double>> blocks,
                     const std::vector<const ceres::Manifold*>& manifolds, double tol) {
  const int nr = f.num_residuals();
  const auto& sizes = f.parameter_block_sizes();
  std::vector<const double*> params;
  for (auto& b : blocks) params.push_back(b.data());
  std::vector<std::vector<double>> jac(blocks.size());
  std::vector<double*> jac_ptrs;
  for (size_t i = 0; i < blocks.size(); ++i) {
    jac[i].resize(static_cast<size_t>(nr * sizes[i]));
    jac_ptrs.push_back(jac[i].data());
  }
  std::vector<double> r0(static_cast<size_t>(nr));
  ASSERT_TRUE(f.Evaluate(params.data(), r0.data(), jac_ptrs.data()));
  const double h = 1e-6;
  for (size_t i = 0; i < blocks.size(); ++i) {
    const int ambient = sizes[i];
    const int tangent = manifolds[i] ? manifolds[i]->TangentSize() : ambient;
    for (int k = 0; k < tangent; ++k) {
      std::vector<double> d(static_cast<size_t>(tangent), 0.0);
      std::vector<double> rp(static_cast<size_t>(nr)), rm(static_cast<size_t>(nr));
      for (double sign : {1.0, -1.0}) {
        d[static_cast<size_t>(k)] = sign * h;
        std::vector<double> moved(blocks[i].size());
        if (manifolds[i]) {
          manifolds[i]->Plus(blocks[i].data(), d.data(), moved.data());
        } else {
          for (size_t j = 0; j < moved.size(); ++j) moved[j] = blocks[i][j] + d[j];
        }
        std::vector<const double*> p2 = params;
        p2[i] = moved.data();
        ASSERT_TRUE(f.Evaluate(p2.data(), sign > 0 ? rp.data() : rm.data(), nullptr));
      }
      for (int r = 0; r < nr; ++r) {
        const double numeric = (rp[static_cast<size_t>(r)] - rm[static_cast<size_t>(r)]) / (2 * h);
        const double analytic = jac[i][static_cast<size_t>(r * ambient + k)];
        EXPECT_NEAR(analytic, numeric, tol * std::max(1.0, std::abs(numeric)))
            << "block " << i << " tangent " << k << " residual " << r;
      }
    }
    // The unused ambient column of a pose block is zero ([J_local | 0] convention).
    for (int k = tangent; k < ambient; ++k)
      for (int r = 0; r < nr; ++r) EXPECT_EQ(jac[i][static_cast<size_t>(r * ambient + k)], 0.0);
  }
}

std::vector<double> pose_block(const NavState& x) {
  std::vector<double> p(7), sb(9);
  to_blocks(x, p.data(), sb.data());
  return p;
}
std::vector<double> sb_block(const NavState& x) {
  std::vector<double> p(7), sb(9);
  to_blocks(x, p.data(), sb.data());
  return sb;
}

TEST(PoseManifold, PlusMinusInverse) {
  const PoseManifold m;
  NavState x;
  x.q_world_body = lie::exp_quat(Eigen::Vector3d(0.3, -0.5, 1.0));
  x.p_world_body = Eigen::Vector3d(1, 2, 3);
  const auto p = pose_block(x);
  const double d[6] = {0.1, -0.2, 0.3, 0.05, -0.02, 0.2};
  double y[7], back[6];
  m.Plus(p.data(), d, y);
  m.Minus(y, p.data(), back);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(back[i], d[i], 1e-12);
}

TEST(ImuFactor, ResidualVanishesAtTruthAndJacobiansMatchNumeric) {
  const AnalyticMotion m;
  ImuNoise noise;
  auto pre = std::make_shared<Preintegration>(at(0.2), Eigen::Vector3d(0.01, 0.0, -0.01),
                                              Eigen::Vector3d(0.05, -0.02, 0.03), noise);
  ASSERT_TRUE(pre->integrate(m.imu(0.1, 0.5, 400, Eigen::Vector3d(0.01, 0.0, -0.01), Eigen::Vector3d(0.05, -0.02, 0.03)),
                             at(0.4)));
  const ImuFactor f(pre, m.gravity);
  NavState xi = m.state(0.2), xj = m.state(0.4);
  xi.bias_gyro = xj.bias_gyro = Eigen::Vector3d(0.01, 0.0, -0.01);
  xi.bias_accel = xj.bias_accel = Eigen::Vector3d(0.05, -0.02, 0.03);
  EXPECT_LT(pre->residual(xi, xj, m.gravity).norm(), 1e-4);
  // Away from the truth and from the bias linearisation point, so that every term is exercised.
  xi.q_world_body = xi.q_world_body * lie::exp_quat(Eigen::Vector3d(0.05, -0.03, 0.08));
  xj.p_world_body += Eigen::Vector3d(0.2, -0.1, 0.05);
  xi.v_world += Eigen::Vector3d(0.3, 0.1, -0.2);
  xi.bias_gyro += Eigen::Vector3d(0.02, -0.03, 0.01);
  xi.bias_accel += Eigen::Vector3d(-0.1, 0.2, 0.05);
  const PoseManifold pm;
  check_jacobians(f, {pose_block(xi), sb_block(xi), pose_block(xj), sb_block(xj)}, {&pm, nullptr, &pm, nullptr}, 1e-4);
}

TEST(ImuGravityFactor, IsTheImuFactorAtZeroTiltAndItsJacobiansMatchNumeric) {
  const AnalyticMotion m;
  ImuNoise noise;
  const Eigen::Vector3d bg(0.01, 0.0, -0.01), ba(0.05, -0.02, 0.03);
  auto pre = std::make_shared<Preintegration>(at(0.2), bg, ba, noise);
  ASSERT_TRUE(pre->integrate(m.imu(0.1, 0.5, 400, bg, ba), at(0.4)));
  const double g = m.gravity.norm();
  NavState xi = m.state(0.2), xj = m.state(0.4);
  xi.bias_gyro = xj.bias_gyro = bg;
  xi.bias_accel = xj.bias_accel = ba;
  xi.q_world_body = xi.q_world_body * lie::exp_quat(Eigen::Vector3d(0.05, -0.03, 0.08));
  xj.p_world_body += Eigen::Vector3d(0.2, -0.1, 0.05);
  xi.v_world += Eigen::Vector3d(0.3, 0.1, -0.2);
  std::vector<double> blocks[4] = {pose_block(xi), sb_block(xi), pose_block(xj), sb_block(xj)};
  // Zero tilt: gravity along -z, the residual of the plain factor.
  const ImuFactor plain(pre, Eigen::Vector3d(0, 0, -g));
  const ImuGravityFactor tilted(pre, g);
  const double zero[2] = {0.0, 0.0};
  const double* p_plain[4] = {blocks[0].data(), blocks[1].data(), blocks[2].data(), blocks[3].data()};
  const double* p_tilted[5] = {blocks[0].data(), blocks[1].data(), blocks[2].data(), blocks[3].data(), zero};
  double r_plain[15], r_tilted[15];
  ASSERT_TRUE(plain.Evaluate(p_plain, r_plain, nullptr));
  ASSERT_TRUE(tilted.Evaluate(p_tilted, r_tilted, nullptr));
  for (int i = 0; i < 15; ++i) EXPECT_NEAR(r_plain[i], r_tilted[i], 1e-12 * std::max(1.0, std::abs(r_plain[i]))) << i;
  // A tilt keeps |g| and turns it by |tilt| about the horizontal axis (tilt_x, tilt_y, 0).
  const double tilt[2] = {0.03, -0.02};
  const Eigen::Vector3d gt = gravity_from_tilt(tilt, g);
  EXPECT_NEAR(gt.norm(), g, 1e-12);
  EXPECT_NEAR(std::acos(-gt.z() / g), std::hypot(0.03, 0.02), 1e-12);
  EXPECT_NEAR(gt.x(), -g * std::sin(std::hypot(0.03, 0.02)) * (-0.02) / std::hypot(0.03, 0.02), 1e-12);
  const PoseManifold pm;
  check_jacobians(tilted, {blocks[0], blocks[1], blocks[2], blocks[3], {0.03, -0.02}},
                  {&pm, nullptr, &pm, nullptr, nullptr}, 1e-4);
}

/// Two states up to 0.8 rad and 1.7 m apart, the first anywhere within 10 m of the origin.
/// Two states whose relative rotation is up to `turn` * sqrt(3) rad.
std::pair<NavState, NavState> random_state_pair(std::mt19937& rng, double turn = 0.8) {
  std::uniform_real_distribution<double> u(-1, 1);
  NavState a, b;
  a.q_world_body = lie::exp_quat(Eigen::Vector3d(u(rng), u(rng), u(rng)));
  b.q_world_body = a.q_world_body * lie::exp_quat(turn * Eigen::Vector3d(u(rng), u(rng), u(rng)));
  a.p_world_body = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 10;
  b.p_world_body = a.p_world_body + Eigen::Vector3d(u(rng), u(rng), u(rng));
  return {a, b};
}

TEST(PointToSurfelFactor, ResidualIsSignedPlaneDistanceOfTheInterpolatedPoint) {
  // Relative rotations from tiny to large, so both the series and the closed form of the per-point
  // rotation are checked against lie::interpolate's quaternion path; s at the ends and inside.
  const Eigen::Vector3d axis = Eigen::Vector3d(-0.3, 0.2, 0.9).normalized();
  for (const double angle : {0.0, 1e-7, 1e-3, 0.05, 0.099, 0.101, 0.3, 0.9, 2.5}) {
    for (const double s : {0.0, 0.3, 0.77, 1.0}) {
      NavState a, b;
      a.q_world_body = lie::exp_quat(Eigen::Vector3d(0.1, 0.2, 0.3));
      a.p_world_body = Eigen::Vector3d(1, 0, 0);
      b.q_world_body = a.q_world_body * lie::exp_quat(angle * axis);
      b.p_world_body = Eigen::Vector3d(2, 1, 0.5);
      const Eigen::Vector3d f(4, -1, 2), n = Eigen::Vector3d(1, 2, 2).normalized(), mu(3, 0, 1);
      const PointToSurfelFactor factor(f, s, n, mu, 2.0);
      const auto pa = pose_block(a), pb = pose_block(b);
      const double* params[] = {pa.data(), pb.data()};
      double r = 0;
      ASSERT_TRUE(factor.Evaluate(params, &r, nullptr));
      const Pose Ts = lie::interpolate(a.T_world_body(), b.T_world_body(), s);
      EXPECT_NEAR(r, 2.0 * n.dot(Ts * f - mu), 1e-13) << "angle " << angle << ", s " << s;
    }
  }
}

TEST(PointToSurfelFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const PoseManifold pm;
  for (int trial = 0; trial < 20; ++trial) {
    const auto [a, b] = random_state_pair(rng, trial % 2 == 0 ? 0.8 : 0.03);  // per-point angle above and below 0.1
    const Eigen::Vector3d f = 20 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d n = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const double s = 0.5 * (u(rng) + 1);
    const PointToSurfelFactor factor(f, s, n, Eigen::Vector3d(u(rng), u(rng), u(rng)), 1.5);
    check_jacobians(factor, {pose_block(a), pose_block(b)}, {&pm, &pm}, 1e-5);
    const PointToSurfelFactorSingle single(f, n, Eigen::Vector3d::Zero(), 0.7);
    check_jacobians(single, {pose_block(a)}, {&pm}, 1e-5);
  }
}

TEST(PointToSurfelBatchFactor, JacobiansMatchNumericInsideAndOutsideTheHuberRegion) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1, 1);
  const PoseManifold pm;
  for (int trial = 0; trial < 10; ++trial) {
    const auto [a, b] = random_state_pair(rng, trial % 2 == 0 ? 0.8 : 0.03);
    std::vector<PointToSurfelBatchFactor::Item> items;
    for (int k = 0; k < 8; ++k) {
      items.push_back({20 * Eigen::Vector3d(u(rng), u(rng), u(rng)), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized(),
                       Eigen::Vector3d(u(rng), u(rng), u(rng)), 0.5 * (u(rng) + 1), 1.0 + u(rng) * 0.5});
    }
    // Residuals reach tens of units: a threshold of 3 puts some inside and some outside.
    const PointToSurfelBatchFactor batch(items, 3.0);
    check_jacobians(batch, {pose_block(a), pose_block(b)}, {&pm, &pm}, 1e-5);
  }
}

TEST(PointToSurfelBatchFactor, CostAndGradientEqualSingleFactorsWithHuberLoss) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  NavState a, b;
  a.q_world_body = lie::exp_quat(Eigen::Vector3d(0.3, -0.2, 0.5));
  b.q_world_body = a.q_world_body * lie::exp_quat(Eigen::Vector3d(0.05, 0.02, -0.1));
  a.p_world_body = Eigen::Vector3d(3, 1, 0);
  b.p_world_body = Eigen::Vector3d(3.4, 1.1, 0.05);
  const auto pa = pose_block(a), pb = pose_block(b);
  const double* params[] = {pa.data(), pb.data()};
  const double huber = 2.0;
  const ceres::HuberLoss loss(huber);
  std::vector<PointToSurfelBatchFactor::Item> items;
  double cost_single = 0;
  Eigen::Matrix<double, 1, 14> grad_single = Eigen::Matrix<double, 1, 14>::Zero();
  for (int k = 0; k < 50; ++k) {
    const PointToSurfelBatchFactor::Item it{10 * Eigen::Vector3d(u(rng), u(rng), u(rng)),
                                            Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized(),
                                            Eigen::Vector3d(u(rng), u(rng), u(rng)), 0.5 * (u(rng) + 1), 20.0};
    items.push_back(it);
    const PointToSurfelFactor single(it.f_body, it.s, it.normal, it.mean, it.weight);
    double r = 0;
    Eigen::Matrix<double, 1, 7, Eigen::RowMajor> Ja, Jb;
    double* jac[] = {Ja.data(), Jb.data()};
    ASSERT_TRUE(single.Evaluate(params, &r, jac));
    double rho[3];
    loss.Evaluate(r * r, rho);
    cost_single += 0.5 * rho[0];
    grad_single.leftCols<7>() += rho[1] * r * Ja;
    grad_single.rightCols<7>() += rho[1] * r * Jb;
  }
  const PointToSurfelBatchFactor batch(items, huber);
  std::vector<double> r(items.size());
  Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor> Ja(items.size(), 7), Jb(items.size(), 7);
  double* jac[] = {Ja.data(), Jb.data()};
  ASSERT_TRUE(batch.Evaluate(params, r.data(), jac));
  const Eigen::Map<const Eigen::VectorXd> rv(r.data(), static_cast<Eigen::Index>(r.size()));
  int outside = 0;
  for (double x : r) outside += std::abs(x) > huber ? 1 : 0;
  EXPECT_GT(outside, 5);  // the comparison covers the robust branch
  EXPECT_NEAR(0.5 * rv.squaredNorm(), cost_single, 1e-9 * cost_single);
  Eigen::Matrix<double, 1, 14> grad_batch;
  grad_batch << rv.transpose() * Ja, rv.transpose() * Jb;
  EXPECT_NEAR((grad_batch - grad_single).norm(), 0.0, 1e-9 * grad_single.norm());
}

}  // namespace
}  // namespace slict::odometry
