#include "slict/interfaces/lie.hpp"

#include <cmath>

namespace slict::lie {
namespace {
constexpr double kSmallAngle = 1e-6;
}

Eigen::Matrix3d hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return S;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& S) { return {S(2, 1), S(0, 2), S(1, 0)}; }

Eigen::Quaterniond exp_quat(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const double half = 0.5 * theta;
  // sin(theta/2)/theta, by its series near 0.
  const double k = theta < kSmallAngle ? 0.5 - theta * theta / 48.0 : std::sin(half) / theta;
  Eigen::Quaterniond q(std::cos(half), k * phi.x(), k * phi.y(), k * phi.z());
  return q.normalized();
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& phi) { return exp_quat(phi).toRotationMatrix(); }

Eigen::Vector3d log_quat(const Eigen::Quaterniond& q_in) {
  // Work with w >= 0 so the angle lands in [0, pi]; atan2 keeps precision near 0 and near pi.
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < kSmallAngle) {
    // theta ~ 2 s, theta / s ~ 2 / w (1 + s^2 / (3 w^2))
    return (2.0 / q.w()) * (1.0 - s * s / (3.0 * q.w() * q.w())) * v;
  }
  const double theta = 2.0 * std::atan2(s, q.w());
  return (theta / s) * v;
}

Eigen::Vector3d log_so3(const Eigen::Matrix3d& R) { return log_quat(Eigen::Quaterniond(R)); }

Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d W = hat(phi);
  if (theta < kSmallAngle) return Eigen::Matrix3d::Identity() - 0.5 * W + W * W / 6.0;
  const double t2 = theta * theta;
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(theta)) / t2 * W + (theta - std::sin(theta)) / (t2 * theta) * W * W;
}

Eigen::Matrix3d right_jacobian_inv(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d W = hat(phi);
  if (theta < kSmallAngle) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 12.0;
  const double t2 = theta * theta;
  // (1 + cos t) / (2 t sin t) = cot(t/2) / (2 t): stable up to and at t = pi.
  const double c = 1.0 / t2 - 1.0 / (2.0 * theta * std::tan(0.5 * theta));
  return Eigen::Matrix3d::Identity() + 0.5 * W + c * W * W;
}

Eigen::Matrix3d left_jacobian(const Eigen::Vector3d& phi) { return right_jacobian(-phi); }

Pose interpolate(const Pose& a, const Pose& b, double s) {
  // eq. (7): R_s = R_a Exp(s Log(R_a^T R_b)), p_s = (1 - s) p_a + s p_b
  const Eigen::Vector3d phi = log_quat(a.q.conjugate() * b.q);
  return Pose(a.q * exp_quat(s * phi), (1.0 - s) * a.p + s * b.p);
}

}  // namespace slict::lie
