#include "slict/loop/acceptance.hpp"

#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>

#include "slict/interfaces/lie.hpp"

namespace slict::loop {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", v);
  return buf;
}

}  // namespace

double translation_observability(const Matrix6d& information) {
  const Eigen::Matrix3d block = information.bottomRightCorner<3, 3>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (block + block.transpose()));
  const Eigen::Vector3d lambda = eig.eigenvalues();
  if (!(lambda[2] > 0)) return 0.0;
  return std::max(lambda[0], 0.0) / lambda[2];
}

std::string acceptance_failure(const IcpResult& icp, const Pose& T_guess, double path_separation,
                               const AcceptanceOptions& options) {
  const double observability = translation_observability(icp.information);
  // Degeneracy first when there is a fit to judge: it explains a registration that slid without converging.
  if (icp.inliers > 0 && observability < options.min_translation_observability) {
    return "translation observability " + num(observability) + " below " +
           num(options.min_translation_observability) + " (degenerate geometry)";
  }
  if (!icp.converged) return "ICP did not converge: " + icp.message;
  if (icp.fitness > options.max_fitness) {
    return "fitness " + num(icp.fitness) + " m above max_fitness " + num(options.max_fitness) + " m";
  }
  if (icp.inlier_ratio < options.min_inlier_ratio) {
    return "inlier ratio " + num(icp.inlier_ratio) + " below min_inlier_ratio " + num(options.min_inlier_ratio);
  }
  const Pose correction = T_guess.inverse() * icp.T_target_source;
  const double max_t = options.max_correction_translation + options.max_correction_translation_per_m * path_separation;
  if (correction.p.norm() > max_t) {
    return "correction of " + num(correction.p.norm()) + " m beyond the odometry bound " + num(max_t) + " m";
  }
  const double angle_deg = lie::log_quat(correction.q).norm() * kRadToDeg;
  const double max_r = options.max_correction_rotation_deg + options.max_correction_rotation_deg_per_m * path_separation;
  if (angle_deg > max_r) {
    return "correction of " + num(angle_deg) + " deg beyond the odometry bound " + num(max_r) + " deg";
  }
  return {};
}

}  // namespace slict::loop
