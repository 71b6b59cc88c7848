#pragma once
// A smooth analytic trajectory with closed-form body rates and specific force, for IMU tests.
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "slict/interfaces/types.hpp"
#include "slict/odometry/state.hpp"

namespace slict::test {

struct AnalyticMotion {
  Eigen::Vector3d gravity{0, 0, -9.80665};

  // Euler angles (internal only) and their rates.
  Eigen::Vector3d rpy(double t) const { return {0.3 * std::sin(1.1 * t), 0.2 * std::sin(0.7 * t + 0.4), 0.8 * t + 0.5 * std::sin(0.9 * t)}; }
  Eigen::Vector3d rpy_dot(double t) const {
    return {0.33 * std::cos(1.1 * t), 0.14 * std::cos(0.7 * t + 0.4), 0.8 + 0.45 * std::cos(0.9 * t)};
  }
  Eigen::Matrix3d R(double t) const {
    const Eigen::Vector3d a = rpy(t);
    return (Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX())).toRotationMatrix();
  }
  Eigen::Vector3d p(double t) const { return {3 * std::sin(0.5 * t), 2 * std::cos(0.4 * t), 0.3 * std::sin(1.3 * t)}; }
  Eigen::Vector3d v(double t) const { return {1.5 * std::cos(0.5 * t), -0.8 * std::sin(0.4 * t), 0.39 * std::cos(1.3 * t)}; }
  Eigen::Vector3d a(double t) const { return {-0.75 * std::sin(0.5 * t), -0.32 * std::cos(0.4 * t), -0.507 * std::sin(1.3 * t)}; }
  Eigen::Vector3d omega_body(double t) const {
    const Eigen::Vector3d e = rpy(t), d = rpy_dot(t);
    const Eigen::Matrix3d Rx = Eigen::AngleAxisd(e.x(), Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d Ry = Eigen::AngleAxisd(e.y(), Eigen::Vector3d::UnitY()).toRotationMatrix();
    return Eigen::Vector3d(d.x(), 0, 0) + Rx.transpose() * Eigen::Vector3d(0, d.y(), 0) +
           Rx.transpose() * Ry.transpose() * Eigen::Vector3d(0, 0, d.z());
  }
  Eigen::Vector3d specific_force_body(double t) const { return R(t).transpose() * (a(t) - gravity); }

  odometry::NavState state(double t) const {
    odometry::NavState x;
    x.stamp = Time::from_ns(static_cast<int64_t>(std::llround(t * 1e9)));
    x.q_world_body = Eigen::Quaterniond(R(t));
    x.p_world_body = p(t);
    x.v_world = v(t);
    return x;
  }

  /// Noise-free samples at `rate_hz` over [t0, t1] (inclusive ends), plus constant biases.
  std::vector<ImuSample> imu(double t0, double t1, double rate_hz, const Eigen::Vector3d& bg = Eigen::Vector3d::Zero(),
                             const Eigen::Vector3d& ba = Eigen::Vector3d::Zero()) const {
    std::vector<ImuSample> out;
    const int n = static_cast<int>(std::ceil((t1 - t0) * rate_hz));
    for (int k = 0; k <= n; ++k) {
      const double t = std::min(t0 + k / rate_hz, t1);
      ImuSample s;
      s.stamp = Time::from_ns(static_cast<int64_t>(std::llround(t * 1e9)));
      s.gyro = omega_body(t) + bg;
      s.accel = specific_force_body(t) + ba;
      out.push_back(s);
    }
    return out;
  }
};

}  // namespace slict::test
