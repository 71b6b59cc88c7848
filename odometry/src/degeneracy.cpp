#include "degeneracy.hpp"

#include <algorithm>

#include <Eigen/Eigenvalues>

namespace slict::odometry {

DegeneracyAnalysis analyse_lidar_degeneracy(const std::vector<LidarConstraint>& constraints, double min_share) {
  DegeneracyAnalysis a;
  a.factors = constraints.size();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const LidarConstraint& k : constraints) c += k.point_world;
  if (!constraints.empty()) c /= static_cast<double>(constraints.size());
  // H = sum score^2 J^T J with J = [n^T, ((x - c) x n)^T]: translation block tt, rotation block rr.
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  for (const LidarConstraint& k : constraints) {
    Eigen::Matrix<double, 6, 1> J;
    J << k.normal, (k.point_world - c).cross(k.normal);
    H.noalias() += (k.score * k.score) * J * J.transpose();
  }
  const double trace = H.topLeftCorner<3, 3>().trace();
  if (!(trace > 0)) {
    a.degenerate_directions = 3;
    a.projector.setZero();
    return a;
  }
  // Schur complement over rotation; a rotation the lidar cannot see either (H_rr singular) is left out
  // of it by the pseudo-inverse.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> er(H.bottomRightCorner<3, 3>());
  const double tol = 1e-9 * std::max(er.eigenvalues().maxCoeff(), 0.0);
  const Eigen::Vector3d inv = (er.eigenvalues().array() > tol).select(er.eigenvalues().array().inverse(), 0.0);
  const Eigen::Matrix3d Hrr_inv = er.eigenvectors() * inv.asDiagonal() * er.eigenvectors().transpose();
  const Eigen::Matrix3d Htr = H.topRightCorner<3, 3>();
  const Eigen::Matrix3d S = H.topLeftCorner<3, 3>() - Htr * Hrr_inv * Htr.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (S + S.transpose()));
  a.eigenvalues = es.eigenvalues().cwiseMax(0.0);
  a.shares = a.eigenvalues / trace;
  a.eigenvectors = es.eigenvectors();
  for (int i = 0; i < 3; ++i) {
    if (a.shares[i] < min_share) {
      ++a.degenerate_directions;
      a.projector -= a.eigenvectors.col(i) * a.eigenvectors.col(i).transpose();
    }
  }
  return a;
}

PositionProjectedFactor::PositionProjectedFactor(std::unique_ptr<ceres::CostFunction> inner,
                                                 const Eigen::Matrix3d& projector, const Eigen::Vector3d& p0_a,
                                                 const Eigen::Vector3d& p0_b)
    : inner_(std::move(inner)), P_(projector), p0_a_(p0_a), p0_b_(p0_b) {
  set_num_residuals(inner_->num_residuals());
  *mutable_parameter_block_sizes() = inner_->parameter_block_sizes();
}

bool PositionProjectedFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  double pose_a[7], pose_b[7];
  const Eigen::Vector3d pa = p0_a_ + P_ * (Eigen::Map<const Eigen::Vector3d>(parameters[0]) - p0_a_);
  const Eigen::Vector3d pb = p0_b_ + P_ * (Eigen::Map<const Eigen::Vector3d>(parameters[1]) - p0_b_);
  for (int i = 0; i < 3; ++i) {
    pose_a[i] = pa[i];
    pose_b[i] = pb[i];
  }
  for (int i = 3; i < 7; ++i) {
    pose_a[i] = parameters[0][i];
    pose_b[i] = parameters[1][i];
  }
  const double* projected[2] = {pose_a, pose_b};
  if (!inner_->Evaluate(projected, residuals, jacobians)) return false;
  if (jacobians == nullptr) return true;
  // d p_projected / d p = P (symmetric): the position columns of every row become J_p P.
  using RowJacobian = Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>;
  for (int b = 0; b < 2; ++b) {
    if (jacobians[b] == nullptr) continue;
    Eigen::Map<RowJacobian> J(jacobians[b], num_residuals(), 7);
    J.leftCols<3>() = J.leftCols<3>() * P_;
  }
  return true;
}

ceres::CostFunction* project_positions(ceres::CostFunction* lidar_factor, const DegeneracyAnalysis& degeneracy,
                                       const double* pose_a, const double* pose_b) {
  if (degeneracy.projector.isIdentity(0.0)) return lidar_factor;
  return new PositionProjectedFactor(std::unique_ptr<ceres::CostFunction>(lidar_factor), degeneracy.projector,
                                     Eigen::Map<const Eigen::Vector3d>(pose_a),
                                     Eigen::Map<const Eigen::Vector3d>(pose_b));
}

AccelBiasHoldFactor::AccelBiasHoldFactor(const Eigen::Vector3d& d_body, const Eigen::Vector3d& bias_hold, double sigma)
    : d_(d_body), hold_(bias_hold), inv_sigma_(1.0 / sigma) {}

bool AccelBiasHoldFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> ba(parameters[0] + 6);
  residuals[0] = inv_sigma_ * d_.dot(ba - hold_);
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 1, 9>> J(jacobians[0]);
    J.setZero();
    J.tail<3>() = inv_sigma_ * d_.transpose();
  }
  return true;
}

}  // namespace slict::odometry
