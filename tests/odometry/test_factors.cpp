// Analytic Jacobians of the IMU and point-to-surfel factors against central differences through
// PoseManifold::Plus, and residuals that vanish at the truth.
#include <gtest/gtest.h>

#include <random>

#include <ceres/ceres.h>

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


/// The Gauss-Newton terms of a factor at one point (ambient columns): 0.5 ||r||^2, J^T r and J^T J.
struct NormalTerms {
  double cost = 0;
  Eigen::Matrix<double, 14, 1> gradient;
  Eigen::Matrix<double, 14, 14> hessian;
};

NormalTerms normal_terms(const ceres::CostFunction& f, const double* const* params) {
  const int nr = f.num_residuals();
  Eigen::VectorXd r(nr);
  Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor> Ja(nr, 7), Jb(nr, 7);
  double* jac[] = {Ja.data(), Jb.data()};
  EXPECT_TRUE(f.Evaluate(params, r.data(), jac));
  Eigen::Matrix<double, Eigen::Dynamic, 14> J(nr, 14);
  J << Ja, Jb;
  NormalTerms t;
  t.cost = 0.5 * r.squaredNorm();
  t.gradient = J.transpose() * r;
  t.hessian = J.transpose() * J;
  // A cost alone (a trust-region candidate) must be the same cost.
  Eigen::VectorXd r_only(nr);
  EXPECT_TRUE(f.Evaluate(params, r_only.data(), nullptr));
  EXPECT_NEAR(0.5 * r_only.squaredNorm(), t.cost, 1e-12 * t.cost);
  return t;
}

std::vector<PointToSurfelBatchFactor::Item> random_items(std::mt19937& rng, int count, bool one_plane) {
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d plane_normal = Eigen::Vector3d(0.2, -0.3, 0.9).normalized();
  std::vector<PointToSurfelBatchFactor::Item> items;
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector3d n = one_plane ? plane_normal : Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    items.push_back({10 * Eigen::Vector3d(u(rng), u(rng), u(rng)), n, Eigen::Vector3d(u(rng), u(rng), u(rng)),
                     one_plane ? 0.0 : 0.5 * (u(rng) + 1), 20.0});
  }
  return items;
}

TEST(PointToSurfelBatchFactor, CompressedRowsKeepCostGradientAndGaussNewtonMatrix) {
  std::mt19937 rng(14);
  int trials = 0;
  for (const bool one_plane : {false, true}) {
    for (const int count : {14, 60, 400}) {
      for (int trial = 0; trial < 3; ++trial) {
        const auto [a, b] = random_state_pair(rng, trial == 0 ? 0.8 : 0.03);
        const auto pa = pose_block(a), pb = pose_block(b);
        const double* params[] = {pa.data(), pb.data()};
        const auto items = random_items(rng, count, one_plane);
        const PointToSurfelBatchFactor each(items, 2.0);
        const PointToSurfelBatchFactor compressed(items, 2.0, PointToSurfelBatchFactor::Rows::kCompressed);
        ASSERT_TRUE(compressed.compressed());
        ASSERT_EQ(compressed.num_residuals(), PointToSurfelBatchFactor::kCompressedRows);
        const NormalTerms e = normal_terms(each, params), c = normal_terms(compressed, params);
        EXPECT_NEAR(c.cost, e.cost, 1e-12 * e.cost);
        EXPECT_LT((c.gradient - e.gradient).norm(), 1e-11 * e.gradient.norm());
        EXPECT_LT((c.hessian - e.hessian).norm(), 1e-11 * e.hessian.norm());
        if (one_plane) {
          // Every point on one plane at s = 0: J^T J has rank 3 (the plane's normal and two tilts), below
          // the 12 tangent columns, so the factorisation meets zero pivots.
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 14, 14>> eig(e.hessian);
          EXPECT_LT(eig.eigenvalues()[10], 1e-9 * eig.eigenvalues()[13]);
        }
        ++trials;
      }
    }
  }
  EXPECT_EQ(trials, 18);
}

TEST(PointToSurfelBatchFactor, FewPointsKeepTheirOwnRows) {
  std::mt19937 rng(15);
  const auto items = random_items(rng, PointToSurfelBatchFactor::kCompressedRows, false);
  const PointToSurfelBatchFactor f(items, 2.0, PointToSurfelBatchFactor::Rows::kCompressed);
  EXPECT_FALSE(f.compressed());
  EXPECT_EQ(f.num_residuals(), PointToSurfelBatchFactor::kCompressedRows);
}

TEST(PointToSurfelBatchFactor, CeresSolvesCompressedAndPerPointRowsToTheSamePoses) {
  // A segment pulled towards surfels from a perturbed start: the trust-region path depends on the rows
  // only through J^T J, J^T r and ||r||, so both forms take the same steps up to rounding.
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> u(-1, 1);
  NavState a, b;
  a.q_world_body = lie::exp_quat(Eigen::Vector3d(0.1, -0.05, 0.3));
  b.q_world_body = a.q_world_body * lie::exp_quat(Eigen::Vector3d(0.01, 0.0, 0.04));
  a.p_world_body = Eigen::Vector3d(1, 2, 0.5);
  b.p_world_body = Eigen::Vector3d(1.6, 2.1, 0.52);
  const auto pa = pose_block(a), pb = pose_block(b);
  std::vector<PointToSurfelBatchFactor::Item> items;
  for (int k = 0; k < 300; ++k) {
    PointToSurfelBatchFactor::Item it{8 * Eigen::Vector3d(u(rng), u(rng), u(rng)),
                                      Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized(), Eigen::Vector3d::Zero(),
                                      0.5 * (u(rng) + 1), 1.0};
    // The surfel's mean: the point where the true poses put it, plus noise along the normal (the Huber branch
    // is covered by the test above).
    const PointToSurfelFactor probe(it.f_body, it.s, it.normal, Eigen::Vector3d::Zero(), 1.0);
    const double* params[] = {pa.data(), pb.data()};
    double r = 0;
    ASSERT_TRUE(probe.Evaluate(params, &r, nullptr));
    it.mean = r * it.normal + 0.01 * u(rng) * it.normal;
    items.push_back(it);
  }
  std::vector<double> start_a = pa, start_b = pb;
  start_a[0] += 0.05;
  start_b[1] -= 0.04;
  PoseManifold pm;
  std::vector<std::vector<double>> solved;
  std::vector<int> iterations;
  for (const auto rows : {PointToSurfelBatchFactor::Rows::kEach, PointToSurfelBatchFactor::Rows::kCompressed}) {
    std::vector<double> xa = start_a, xb = start_b;
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    problem.AddParameterBlock(xa.data(), 7, &pm);
    problem.AddParameterBlock(xb.data(), 7, &pm);
    problem.AddResidualBlock(new PointToSurfelBatchFactor(items, 0.1, rows), nullptr, xa.data(), xb.data());
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.max_num_iterations = 20;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    ASSERT_TRUE(summary.IsSolutionUsable());
    iterations.push_back(static_cast<int>(summary.iterations.size()));
    xa.insert(xa.end(), xb.begin(), xb.end());
    solved.push_back(xa);
  }
  EXPECT_EQ(iterations[0], iterations[1]);
  for (size_t i = 0; i < solved[0].size(); ++i) EXPECT_NEAR(solved[0][i], solved[1][i], 1e-9) << i;
  // And the solve did move the poses: their position errors, 5 and 4 cm at the start, end near the noise.
  const Eigen::Map<const Eigen::Vector3d> ta(pa.data()), tb(pb.data()), sa(solved[1].data()), sb(solved[1].data() + 7);
  EXPECT_LT((sa - ta).norm(), 0.003);
  EXPECT_LT((sb - tb).norm(), 0.003);
}

}  // namespace
}  // namespace slict::odometry
