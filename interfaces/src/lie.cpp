#include "slict/interfaces/lie.hpp"

#include <cmath>

namespace slict::lie {
namespace {
constexpr double kSmallAngle = 1e-6;
constexpr double kSeriesAngle = 0.25;  // rad, below which exp_quat uses its series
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
  const double t2 = phi.squaredNorm();
  double w, k;  // cos(theta/2) and sin(theta/2)/theta
  if (t2 < kSeriesAngle * kSeriesAngle) {
    // Series in h^2 = theta^2/4 up to h^8: the first omitted terms are below 3e-16 for theta < 0.25.
    // Deskew and the continuous-time factor call this per point, with the small angles of one scan.
    const double h2 = 0.25 * t2;
    w = 1.0 - h2 / 2.0 * (1.0 - h2 / 12.0 * (1.0 - h2 / 30.0 * (1.0 - h2 / 56.0)));
    k = 0.5 * (1.0 - h2 / 6.0 * (1.0 - h2 / 20.0 * (1.0 - h2 / 42.0 * (1.0 - h2 / 72.0))));
  } else {
    const double theta = std::sqrt(t2);
    w = std::cos(0.5 * theta);
    k = std::sin(0.5 * theta) / theta;
  }
  Eigen::Quaterniond q(w, k * phi.x(), k * phi.y(), k * phi.z());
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

Pose interpolate(const Pose& a, const Pose& b, double s) { return Interpolator(a, b).at(s); }

Interpolator::Interpolator(const Pose& a, const Pose& b) : a_(a), b_(b), phi_(log_quat(a.q.conjugate() * b.q)) {}

Pose Interpolator::at(double s) const {
  // eq. (7): R_s = R_a Exp(s Log(R_a^T R_b)), p_s = (1 - s) p_a + s p_b
  return Pose(a_.q * exp_quat(s * phi_), (1.0 - s) * a_.p + s * b_.p);
}

}  // namespace slict::lie
