#pragma once
// A body motion with a closed form, for propagation and deskew tests: constant body rate w,
// R(t) = R0 Exp(w t), and acceleration a_world(t) = a_w + R(t) a_b (a constant world part plus a
// constant body-frame part). With K = [w/|w|]x, th = |w| and Rodrigues Exp(w t) = I + sin(th t) K +
// (1 - cos(th t)) K^2:
//   v(t) = v0 + a_w t + R0 A1(t) a_b,        A1(t) = int_0^t Exp(w s) ds
//        = t I + (1 - cos th t)/th K + (t - sin th t / th) K^2
//   p(t) = p0 + v0 t + a_w t^2 / 2 + R0 A2(t) a_b,  A2(t) = int_0^t A1(s) ds
//        = t^2/2 I + (t/th - sin th t / th^2) K + (t^2/2 - (1 - cos th t)/th^2) K^2
// The IMU measures gyro = w + b_g and accel = R(t)^T (a_world(t) - g_world) + b_a.
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "slict/interfaces/lie.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/odometry/state.hpp"

namespace slict::test {

struct AnalyticMotion {
  Time t_origin = Time::from_ns(1'600'000'000'000'000'000);
  Eigen::Quaterniond q0 = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  Eigen::Vector3d p0{1.0, -2.0, 0.5};
  Eigen::Vector3d v0{2.0, 0.5, -0.1};
  Eigen::Vector3d w_body{0.3, -0.2, 1.0};   // rad/s
  Eigen::Vector3d a_world{0.2, 0.0, 0.1};   // m/s^2
  Eigen::Vector3d a_body{1.0, 0.5, -0.3};   // m/s^2
  Eigen::Vector3d bias_gyro{0.01, -0.02, 0.005};
  Eigen::Vector3d bias_accel{0.05, 0.02, -0.04};
  double gravity = 9.80665;

  double since_origin(Time t) const { return (t - t_origin).seconds(); }
  Eigen::Vector3d g_world() const { return {0.0, 0.0, -gravity}; }

  Eigen::Matrix3d K() const { return lie::hat(w_body.normalized()); }
  double theta() const { return w_body.norm(); }

  Eigen::Quaterniond q(Time t) const { return (q0 * lie::exp_quat(w_body * since_origin(t))).normalized(); }

  Eigen::Matrix3d A1(double t) const {
    const double th = theta();
    const Eigen::Matrix3d k = K();
    return t * Eigen::Matrix3d::Identity() + (1.0 - std::cos(th * t)) / th * k + (t - std::sin(th * t) / th) * k * k;
  }
  Eigen::Matrix3d A2(double t) const {
    const double th = theta();
    const Eigen::Matrix3d k = K();
    return 0.5 * t * t * Eigen::Matrix3d::Identity() + (t / th - std::sin(th * t) / (th * th)) * k +
           (0.5 * t * t - (1.0 - std::cos(th * t)) / (th * th)) * k * k;
  }
  Eigen::Vector3d v(Time t) const {
    const double s = since_origin(t);
    return v0 + a_world * s + q0 * (A1(s) * a_body);
  }
  Eigen::Vector3d p(Time t) const {
    const double s = since_origin(t);
    return p0 + v0 * s + 0.5 * a_world * s * s + q0 * (A2(s) * a_body);
  }
  Pose T_world_body(Time t) const { return Pose(q(t), p(t)); }

  odometry::NavState state(Time t) const {
    odometry::NavState x;
    x.stamp = t;
    x.q_world_body = q(t);
    x.p_world_body = p(t);
    x.v_world = v(t);
    x.bias_gyro = bias_gyro;
    x.bias_accel = bias_accel;
    return x;
  }

  ImuSample imu(Time t) const {
    ImuSample s;
    s.stamp = t;
    s.gyro = w_body + bias_gyro;
    const Eigen::Vector3d acc_world = a_world + q(t) * a_body;
    s.accel = q(t).conjugate() * (acc_world - g_world()) + bias_accel;
    return s;
  }

  /// Samples every `period` from `from` through `to` (inclusive when it falls on the grid).
  std::vector<ImuSample> imu_samples(Time from, Time to, Duration period) const {
    std::vector<ImuSample> out;
    for (Time t = from; t <= to; t += period) out.push_back(imu(t));
    return out;
  }
};

inline double rotation_error(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return lie::log_quat(a.conjugate() * b).norm();
}

}  // namespace slict::test
