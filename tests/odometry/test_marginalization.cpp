// Marginalisation: on a linear-Gaussian chain the prior from the Schur complement reproduces the full
// problem's optimum of the kept blocks exactly; the prior factor's Jacobian through the pose manifold
// matches numeric differentiation.
#include <gtest/gtest.h>

#include <random>

#include <ceres/ceres.h>

#include "slict/interfaces/lie.hpp"
#include "slict/odometry/factors.hpp"
#include "slict/odometry/marginalization.hpp"

namespace slict::odometry {
namespace {

/// r = A x + B y - c on two 3-vectors (B empty for a unary factor).
class LinearFactor final : public ceres::CostFunction {
 public:
  LinearFactor(Eigen::Matrix3d A, Eigen::Matrix3d B, Eigen::Vector3d c, bool binary)
      : A_(std::move(A)), B_(std::move(B)), c_(std::move(c)), binary_(binary) {
    set_num_residuals(3);
    mutable_parameter_block_sizes()->push_back(3);
    if (binary_) mutable_parameter_block_sizes()->push_back(3);
  }
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    Eigen::Vector3d res = A_ * Eigen::Vector3d(p[0][0], p[0][1], p[0][2]) - c_;
    if (binary_) res += B_ * Eigen::Vector3d(p[1][0], p[1][1], p[1][2]);
    Eigen::Map<Eigen::Vector3d> out(r);
    out = res;
    if (J) {
      using RowMat = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
      if (J[0]) Eigen::Map<RowMat>{J[0]} = A_;
      if (binary_ && J[1]) Eigen::Map<RowMat>{J[1]} = B_;
    }
    return true;
  }

 private:
  Eigen::Matrix3d A_, B_;
  Eigen::Vector3d c_;
  bool binary_;
};

Eigen::Matrix3d random_matrix(std::mt19937& rng) {
  std::normal_distribution<double> n;
  Eigen::Matrix3d M;
  for (int i = 0; i < 9; ++i) M(i / 3, i % 3) = n(rng);
  return M + 3 * Eigen::Matrix3d::Identity();
}
Eigen::Vector3d random_vector(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return {n(rng), n(rng), n(rng)};
}

void solve(ceres::Problem& p) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.function_tolerance = 1e-16;
  o.gradient_tolerance = 1e-16;
  o.parameter_tolerance = 1e-16;
  ceres::Solver::Summary s;
  ceres::Solve(o, &p, &s);
}

TEST(Marginalization, SchurPriorReproducesTheFullOptimumOnALinearChain) {
  std::mt19937 rng(3);
  auto f1 = std::make_unique<LinearFactor>(random_matrix(rng), Eigen::Matrix3d::Zero(), random_vector(rng), false);
  auto f12 = std::make_unique<LinearFactor>(random_matrix(rng), random_matrix(rng), random_vector(rng), true);
  auto f23 = std::make_unique<LinearFactor>(random_matrix(rng), random_matrix(rng), random_vector(rng), true);
  auto f3 = std::make_unique<LinearFactor>(random_matrix(rng), Eigen::Matrix3d::Zero(), random_vector(rng), false);

  double x1[3] = {0.1, 0.2, 0.3}, x2[3] = {1, -1, 0.5}, x3[3] = {0, 0, 0};
  // Full problem (the problem does not own the factors).
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  double a1[3], a2[3], a3[3];
  std::copy(x1, x1 + 3, a1);
  std::copy(x2, x2 + 3, a2);
  std::copy(x3, x3 + 3, a3);
  {
    ceres::Problem full(po);
    full.AddResidualBlock(f1.get(), nullptr, a1);
    full.AddResidualBlock(f12.get(), nullptr, a1, a2);
    full.AddResidualBlock(f23.get(), nullptr, a2, a3);
    full.AddResidualBlock(f3.get(), nullptr, a3);
    solve(full);
  }
  // Marginalise x1 at an arbitrary linearisation point (exact for linear factors).
  Marginalizer m;
  m.set_block(x1, BlockKind::kEuclidean, 3);
  m.set_block(x2, BlockKind::kEuclidean, 3);
  m.add_factor(f1.get(), nullptr, {x1});
  m.add_factor(f12.get(), nullptr, {x1, x2});
  auto prior = m.marginalize({x1});
  ASSERT_TRUE(prior.ok()) << prior.error().to_string();
  ASSERT_EQ(prior->blocks.size(), 1u);
  EXPECT_EQ(prior->blocks[0].block, x2);
  EXPECT_EQ(prior->J.rows(), 3);
  {
    ceres::Problem reduced(po);
    auto pf = std::make_unique<PriorFactor>(std::make_shared<Prior>(*prior));
    reduced.AddResidualBlock(pf.get(), nullptr, x2);
    reduced.AddResidualBlock(f23.get(), nullptr, x2, x3);
    reduced.AddResidualBlock(f3.get(), nullptr, x3);
    solve(reduced);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(x2[i], a2[i], 1e-9);
    EXPECT_NEAR(x3[i], a3[i], 1e-9);
  }
}

TEST(Marginalization, PriorOnAPoseHasTheRightJacobian) {
  Prior prior;
  NavState x;
  x.q_world_body = lie::exp_quat(Eigen::Vector3d(0.2, -0.4, 0.9));
  x.p_world_body = Eigen::Vector3d(1, 2, 3);
  double pose0[7], sb0[9];
  to_blocks(x, pose0, sb0);
  prior.blocks.push_back(PriorBlock{pose0, BlockKind::kPose, 7, std::vector<double>(pose0, pose0 + 7)});
  std::mt19937 rng(5);
  prior.J = Eigen::MatrixXd::Random(6, 6) + 2 * Eigen::MatrixXd::Identity(6, 6);
  prior.r0 = Eigen::VectorXd::Random(6);
  const PriorFactor f(std::make_shared<Prior>(prior));
  // Evaluate away from the linearisation point.
  double pose[7];
  const double d[6] = {0.3, -0.1, 0.2, 0.4, 0.1, -0.3};
  PoseManifold pm;
  pm.Plus(pose0, d, pose);
  double J[42], r[6];
  const double* params[] = {pose};
  double* jac[] = {J};
  ASSERT_TRUE(f.Evaluate(params, r, jac));
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    double dp[6] = {0, 0, 0, 0, 0, 0}, xp[7], xm[7], rp[6], rm[6];
    dp[k] = h;
    pm.Plus(pose, dp, xp);
    dp[k] = -h;
    pm.Plus(pose, dp, xm);
    const double* pp[] = {xp};
    const double* pmm[] = {xm};
    f.Evaluate(pp, rp, nullptr);
    f.Evaluate(pmm, rm, nullptr);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(J[i * 7 + k], (rp[i] - rm[i]) / (2 * h), 1e-6) << i << " " << k;
  }
  for (int i = 0; i < 6; ++i) EXPECT_EQ(J[i * 7 + 6], 0.0);
}

}  // namespace
}  // namespace slict::odometry
