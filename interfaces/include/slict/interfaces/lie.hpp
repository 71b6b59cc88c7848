#pragma once
// SO(3) and pose helpers used by propagation, preintegration and the continuous-time factor.
// Conventions: Exp maps a rotation vector (axis * angle, rad) to a rotation; Log is its inverse
// with angle in [0, pi]. The right Jacobian satisfies Exp(phi + d) ~= Exp(phi) Exp(Jr(phi) d).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "slict/interfaces/pose.hpp"

namespace slict::lie {

/// [v]x, the skew-symmetric matrix with hat(a) b = a x b.
Eigen::Matrix3d hat(const Eigen::Vector3d& v);
Eigen::Vector3d vee(const Eigen::Matrix3d& S);

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& phi);
Eigen::Quaterniond exp_quat(const Eigen::Vector3d& phi);
/// Rotation vector of R, angle in [0, pi]; accurate near identity and near pi.
Eigen::Vector3d log_so3(const Eigen::Matrix3d& R);
Eigen::Vector3d log_quat(const Eigen::Quaterniond& q);

/// Right Jacobian Jr(phi) and its inverse.
Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& phi);
Eigen::Matrix3d right_jacobian_inv(const Eigen::Vector3d& phi);
/// Left Jacobian Jl(phi) = Jr(-phi).
Eigen::Matrix3d left_jacobian(const Eigen::Vector3d& phi);

/// eq. (7) of METHOD.md: R_s = R_a Exp(s Log(R_a^T R_b)), p_s = (1-s) p_a + s p_b, s in [0, 1]
/// (values outside extrapolate along the same geodesic).
Pose interpolate(const Pose& a, const Pose& b, double s);

/// interpolate() between two fixed poses, with Log(R_a^T R_b) computed once: for deskewing many points.
class Interpolator {
 public:
  Interpolator(const Pose& a, const Pose& b);
  Pose at(double s) const;

 private:
  Pose a_, b_;
  Eigen::Vector3d phi_;
};

}  // namespace slict::lie
