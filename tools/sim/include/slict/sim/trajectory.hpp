#pragma once
// The true motion of the body (IMU) frame: position and yaw/pitch/roll as quintic B-splines of time,
// so position is C4 and rotation C4 (angular rate C3). Rotations leave this API as quaternions only.
#include <Eigen/Core>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/sim/bspline.hpp"

namespace slict::sim {

/// The body state at one instant, everything in SI units.
struct KinematicState {
  Pose T_world_body;
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();      // m/s
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();      // m/s^2 (kinematic, gravity not included)
  Eigen::Vector3d jerk_world = Eigen::Vector3d::Zero();   // m/s^3
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();   // rad/s, R^T dR/dt = [omega]x
  Eigen::Vector3d alpha_body = Eigen::Vector3d::Zero();   // rad/s^2, d(omega_body)/dt
};

/// Control points per channel: rows 0-2 position (m), rows 3-5 yaw, pitch, roll (rad, unwrapped);
/// R_world_body = Rz(yaw) Ry(pitch) Rx(roll). Pitch must stay inside (-pi/2, pi/2).
class Trajectory {
 public:
  using Spline = QuinticBSpline<6>;

  Trajectory() = default;
  /// `origin` is the time that spline time 0 stands for.
  Trajectory(Time origin, Spline spline) : origin_(origin), spline_(std::move(spline)) {}

  Time begin() const { return to_time(spline_.begin()); }
  Time end() const { return to_time(spline_.end()); }
  Time origin() const { return origin_; }
  const Spline& spline() const { return spline_; }

  KinematicState evaluate(Time t) const;
  Pose pose(Time t) const;
  /// Same, at spline time s in seconds since origin() (for code that already works in seconds).
  KinematicState evaluate_seconds(double s) const;
  Pose pose_seconds(double s) const;

  double seconds_since_origin(Time t) const { return (t - origin_).seconds(); }

 private:
  Time to_time(double s) const { return origin_ + Duration::seconds(s); }

  Time origin_;
  Spline spline_;
};

/// R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Quaterniond quaternion_from_ypr(double yaw, double pitch, double roll);

}  // namespace slict::sim
