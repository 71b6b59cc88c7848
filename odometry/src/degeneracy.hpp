#pragma once
// Degenerate geometry (issue 5): the rigid translations of the window that the lidar factors cannot
// determine, found from the eigenvalues of the lidar information, and the factors that leave those
// directions to the IMU.
//
// Detection. A point-to-surfel factor r = (score / sigma) n^T (x_world - mu) sees a rigid motion
// (dp, dtheta) of the window, applied about the centroid c of the factor points, through the row
// J = [n^T, ((x - c) x n)^T]. H = sum score^2 J^T J is the lidar information in units of sigma^-2. A
// rotation may absorb part of a translation, so translations are judged by the Schur complement
// S = H_tt - H_tr H_rr^-1 H_rt. Its eigenvalues are normalised by trace(H_tt) = sum score^2: the share of
// the lidar's translation information that lies along each eigenvector (1/3 each for a scene that
// constrains all directions alike, 0 along the axis of a featureless corridor). A direction is degenerate
// when its share is below EstimatorOptions::degeneracy_min_eigenvalue.
//
// Handling. (1) Solution remapping (Zhang, Kaess and Singh, ICRA 2016): the lidar's update is confined
// to the well-conditioned subspace. A lidar factor sees each state's position as p0 + P (p - p0), with
// P = I - sum d d^T over the degenerate directions d and p0 the position when the factor was built, so
// the lidar neither moves the window along d nor puts information on it; rotations stay with the lidar.
// (2) The IMU then carries d, and nothing observes the accelerometer bias along d any more: left free,
// the solve uses it to absorb small inconsistencies of the other axes (it is weakly tied to them through
// the body's rotation) and the error integrates twice along d. Each state's bias along d is held at its
// value from the last non-degenerate window (AccelBiasHoldFactor), with the bias random walk over the
// window as its standard deviation. These holds are not marginalised.
#include <memory>
#include <vector>

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

#include "slict/odometry/factors.hpp"

namespace slict::odometry {

/// One point-to-surfel factor as the analysis sees it.
struct LidarConstraint {
  Eigen::Vector3d point_world;  // the factor point at the current estimate
  Eigen::Vector3d normal;       // surfel normal (unit)
  double score = 0;             // association score in [0, 1]: the factor weight is score / sigma
};

struct DegeneracyAnalysis {
  size_t factors = 0;
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  // of S, ascending, in ideal factors (score 1)
  Eigen::Vector3d shares = Eigen::Vector3d::Zero();       // eigenvalues / trace(H_tt), ascending
  Eigen::Matrix3d eigenvectors = Eigen::Matrix3d::Identity();  // columns, world frame, with the eigenvalues
  int degenerate_directions = 0;  // shares below the threshold: eigenvectors 0 .. degenerate_directions - 1
  Eigen::Matrix3d projector = Eigen::Matrix3d::Identity();  // onto the well-conditioned translations

  bool degenerate() const { return degenerate_directions > 0; }
  Eigen::Vector3d direction(int i) const { return eigenvectors.col(i); }
  Eigen::Vector3d weakest_direction() const { return eigenvectors.col(0); }
};

/// Eigen-analysis of the lidar translation information; `min_share` is the threshold on the normalised
/// eigenvalues. With no factors every direction is degenerate.
DegeneracyAnalysis analyse_lidar_degeneracy(const std::vector<LidarConstraint>& constraints, double min_share);

/// A factor on two pose blocks (eq. 7, one point or a batch) that sees the states' positions only in the
/// well-conditioned subspace (see the top of this file): r'(p_a, q_a, p_b, q_b) = r(p0_a + P (p_a - p0_a), q_a,
/// p0_b + P (p_b - p0_b), q_b), so its position Jacobians become J_p P. Equal to the wrapped factor at
/// p = p0 and wherever P = I. Blocks: pose_a, pose_b (7 each, PoseManifold).
class PositionProjectedFactor final : public ceres::CostFunction {
 public:
  PositionProjectedFactor(std::unique_ptr<ceres::CostFunction> inner, const Eigen::Matrix3d& projector,
                          const Eigen::Vector3d& p0_a, const Eigen::Vector3d& p0_b);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  Eigen::Matrix3d P_;
  Eigen::Vector3d p0_a_, p0_b_;
};

/// `lidar_factor` (on pose blocks a and b, owned by the result) as it is when the analysis found nothing
/// to hand to the IMU, else wrapped in PositionProjectedFactor with p0 read from the blocks now.
ceres::CostFunction* project_positions(ceres::CostFunction* lidar_factor, const DegeneracyAnalysis& degeneracy,
                                       const double* pose_a, const double* pose_b);

/// Holds the accelerometer bias along a degenerate direction: r = d_body^T (b_a - b_a_hold) / sigma on a
/// speed_bias block (v, b_g, b_a); d_body is the world direction in the state's body frame (unit).
class AccelBiasHoldFactor final : public ceres::SizedCostFunction<1, 9> {
 public:
  AccelBiasHoldFactor(const Eigen::Vector3d& d_body, const Eigen::Vector3d& bias_hold, double sigma);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d d_;
  Eigen::Vector3d hold_;
  double inv_sigma_;
};

}  // namespace slict::odometry
