#pragma once
// Ceres factors of the sliding window (METHOD.md eq. 1-2, 7) with analytic Jacobians.
//
// Parameter blocks per state: pose[7] = (p_world_body (3), q_world_body (x, y, z, w)) on PoseManifold
// (p + dp, q * Exp(dtheta): a right perturbation), and speed_bias[9] = (v_world, b_g, b_a), Euclidean.
// Jacobians are returned in ambient coordinates as [J_local | 0]: PoseManifold's PlusJacobian is the lifting
// [I6; 0], so Ceres recovers J_local exactly. Tests check every Jacobian against numeric differentiation
// through Plus.
#include <memory>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/manifold.h>
#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

#include "slict/odometry/preintegration.hpp"
#include "slict/odometry/state.hpp"

namespace slict::odometry {

class PoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// Packs/unpacks NavState into the two parameter blocks.
void to_blocks(const NavState& x, double* pose7, double* speed_bias9);
void from_blocks(const double* pose7, const double* speed_bias9, NavState& x);

/// IMU preintegration factor between states i and j: 15 residuals weighted by the preintegration's
/// square-root information. Blocks: pose_i, speed_bias_i, pose_j, speed_bias_j.
class ImuFactor final : public ceres::SizedCostFunction<15, 7, 9, 7, 9> {
 public:
  ImuFactor(std::shared_ptr<const Preintegration> preintegration, const Eigen::Vector3d& gravity_world);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  std::shared_ptr<const Preintegration> pre_;
  Eigen::Vector3d g_;
  Eigen::Matrix<double, 15, 15> sqrt_info_;
};

/// Gravity in the world (map) frame from its tilt block (2 parameters, rad):
/// g = Exp((tilt_x, tilt_y, 0)) (0, 0, -gravity). The estimator's world is the frame of its map; the
/// tilt is what a static initialisation cannot know (an accelerometer bias looks like a tilt at rest).
Eigen::Vector3d gravity_from_tilt(const double* tilt, double gravity);
/// d gravity_from_tilt / d tilt (3 x 2).
Eigen::Matrix<double, 3, 2> gravity_tilt_jacobian(const double* tilt, double gravity);

/// The IMU factor with gravity's direction estimated: blocks pose_i, speed_bias_i, pose_j, speed_bias_j, tilt (2).
class ImuGravityFactor final : public ceres::SizedCostFunction<15, 7, 9, 7, 9, 2> {
 public:
  ImuGravityFactor(std::shared_ptr<const Preintegration> preintegration, double gravity);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  std::shared_ptr<const Preintegration> pre_;
  double gravity_;
  Eigen::Matrix<double, 15, 15> sqrt_info_;
};

/// eq. (7): continuous-time point-to-surfel factor. The raw body-frame point f_body measured at
/// s in [0, 1] between states a and b: r = w n^T (R_s f_body + p_s - mu), R_s = R_a Exp(s Log(R_a^T R_b)),
/// p_s = (1 - s) p_a + s p_b. Blocks: pose_a, pose_b. When a == b (s = 0), pass the same block twice is not
/// allowed by Ceres: use PointToSurfelFactorSingle.
class PointToSurfelFactor final : public ceres::SizedCostFunction<1, 7, 7> {
 public:
  PointToSurfelFactor(const Eigen::Vector3d& f_body, double s, const Eigen::Vector3d& normal,
                      const Eigen::Vector3d& mean, double weight);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d f_, n_, mu_;
  double s_, w_;
};

/// Every eq. (7) factor between the same two states in one cost function (one residual per point).
/// Log(R_a^T R_b) and the Jacobian terms shared by the points are computed once per evaluation, and Ceres
/// handles one residual block per state pair instead of one per point: the solve's cost per point drops.
/// Each residual keeps its own Huber loss (threshold `huber` in units of the weighted residual; <= 0: none),
/// applied as r' = sign(r) sqrt(rho(r^2)), J' = J rho'(r^2) |r| / |r'|, whose cost 0.5 r'^2 = 0.5 rho(r^2) and
/// gradient equal those of a PointToSurfelFactor with ceres::HuberLoss(huber).
///
/// Rows::kCompressed (with more than kCompressedRows points) replaces the K rows by kCompressedRows = 13 with
/// the same cost, gradient and Gauss-Newton matrix: with A = [J | r] (K x 13, J in the two poses' 6 tangent
/// columns each, after the Huber step), A^T A = R^T R for R = D^1/2 L^T P, the pivoted LDL^T = P A^T A P^T
/// (robust for a singular A^T A, as in a corridor); the rows of R replace the K rows (the residual in
/// column 13, the Jacobians in the first 12, the ambient 7th columns 0). Ceres' trust-region step depends on
/// J and r only through J^T J, J^T r, ||r||^2 and J's column norms (the diagonal of J^T J), so the solver
/// takes the same steps in exact arithmetic while its own per-row work (the evaluation checks, the
/// manifold's product, J^T J, J x) is on 13 rows instead of K. Without Jacobians (a candidate's cost) row 0
/// holds ||r|| and the others 0. A row then is not one point's residual: per-point rows need Rows::kEach. Nor
/// are the Jacobian rows the derivatives of the residual rows (R itself moves with the poses), so Ceres'
/// gradient checker does not apply to the compressed form; tests/odometry compare its normal equations.
class PointToSurfelBatchFactor final : public ceres::CostFunction {
 public:
  struct Item {
    Eigen::Vector3d f_body, normal, mean;
    double s = 0, weight = 1;
  };
  enum class Rows { kEach, kCompressed };
  static constexpr int kCompressedRows = 13;
  PointToSurfelBatchFactor(std::vector<Item> items, double huber, Rows rows = Rows::kEach);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  size_t size() const { return items_.size(); }
  bool compressed() const { return compressed_; }

 private:
  bool evaluate_compressed(double const* const* parameters, double* residuals, double** jacobians) const;

  std::vector<Item> items_;
  double huber_;
  bool compressed_;
};

/// Point-to-surfel factor tied to one state (a point measured exactly at a state instant).
class PointToSurfelFactorSingle final : public ceres::SizedCostFunction<1, 7> {
 public:
  PointToSurfelFactorSingle(const Eigen::Vector3d& f_body, const Eigen::Vector3d& normal, const Eigen::Vector3d& mean,
                            double weight);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d f_, n_, mu_;
  double w_;
};

}  // namespace slict::odometry
