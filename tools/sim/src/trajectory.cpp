#include "slict/sim/trajectory.hpp"

#include <cmath>

namespace slict::sim {
namespace {

struct EulerRates {
  double yaw, pitch, roll;
};

/// Body angular rate of R = Rz(psi) Ry(theta) Rx(phi):
/// omega = Rx^T Ry^T (psi' e_z) + Rx^T (theta' e_y) + phi' e_x.
Eigen::Vector3d body_rate(const EulerRates& angle, const EulerRates& rate) {
  const double sp = std::sin(angle.roll), cp = std::cos(angle.roll);
  const double st = std::sin(angle.pitch), ct = std::cos(angle.pitch);
  return {rate.roll - rate.yaw * st,                 //
          rate.pitch * cp + rate.yaw * ct * sp,      //
          -rate.pitch * sp + rate.yaw * ct * cp};
}

/// d/dt of body_rate(), by the product rule on each term.
Eigen::Vector3d body_rate_derivative(const EulerRates& a, const EulerRates& d1, const EulerRates& d2) {
  const double sp = std::sin(a.roll), cp = std::cos(a.roll);
  const double st = std::sin(a.pitch), ct = std::cos(a.pitch);
  const double x = d2.roll - d2.yaw * st - d1.yaw * d1.pitch * ct;
  const double y = d2.pitch * cp - d1.pitch * d1.roll * sp + d2.yaw * ct * sp - d1.yaw * d1.pitch * st * sp +
                   d1.yaw * d1.roll * ct * cp;
  const double z = -d2.pitch * sp - d1.pitch * d1.roll * cp + d2.yaw * ct * cp - d1.yaw * d1.pitch * st * cp -
                   d1.yaw * d1.roll * ct * sp;
  return {x, y, z};
}

EulerRates euler_column(const Trajectory::Spline::Derivatives& d, int order) {
  return {d(3, order), d(4, order), d(5, order)};
}

}  // namespace

Eigen::Quaterniond quaternion_from_ypr(double yaw, double pitch, double roll) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

KinematicState Trajectory::evaluate_seconds(double s) const {
  const Spline::Derivatives d = spline_.evaluate(s, 3);
  KinematicState x;
  const EulerRates angle = euler_column(d, 0);
  x.T_world_body = Pose(quaternion_from_ypr(angle.yaw, angle.pitch, angle.roll), Eigen::Vector3d(d.block<3, 1>(0, 0)));
  x.v_world = d.block<3, 1>(0, 1);
  x.a_world = d.block<3, 1>(0, 2);
  x.jerk_world = d.block<3, 1>(0, 3);
  x.omega_body = body_rate(angle, euler_column(d, 1));
  x.alpha_body = body_rate_derivative(angle, euler_column(d, 1), euler_column(d, 2));
  return x;
}

Pose Trajectory::pose_seconds(double s) const {
  const Spline::Derivatives d = spline_.evaluate(s, 0);
  return Pose(quaternion_from_ypr(d(3, 0), d(4, 0), d(5, 0)), Eigen::Vector3d(d.block<3, 1>(0, 0)));
}

KinematicState Trajectory::evaluate(Time t) const { return evaluate_seconds(seconds_since_origin(t)); }
Pose Trajectory::pose(Time t) const { return pose_seconds(seconds_since_origin(t)); }

}  // namespace slict::sim
