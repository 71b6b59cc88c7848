#pragma once
// Helpers shared by the simulator tests: short scenarios, an independent IMU integrator, and the
// distance of a cloud's points to the true surfaces.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "slict/interfaces/lie.hpp"
#include "slict/sim/scenario.hpp"

namespace slict::sim::testing {

/// A built-in scenario, `seconds` long, optionally noise-free; fails the test on error.
inline ScenarioOptions short_scenario(const std::string& name, double seconds, bool noise_free) {
  auto s = preset_scenario(name);
  EXPECT_TRUE(s.ok());
  ScenarioOptions out = *s;
  out.duration = Duration::seconds(seconds);
  if (noise_free) make_noise_free(out);
  return out;
}

/// Runs the slict_sim binary with `args`; its stdout and stderr into `output`; returns pclose's status.
inline int run_sim_binary(const std::string& args, std::string& output) {
  FILE* p = popen((std::string(SLICT_SIM_BINARY) + " " + args + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof(buf), p)) output.append(buf, n);
  return pclose(p);
}

inline std::unique_ptr<Simulation> create(const ScenarioOptions& s) {
  auto sim = Simulation::create(s);
  EXPECT_TRUE(sim.ok()) << (sim.ok() ? "" : sim.error().to_string());
  return sim.ok() ? std::move(*sim) : nullptr;
}

struct NavState {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // R_world_body
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

/// Integrates measured IMU samples [first, last] from `x0` at samples[first].t_true, removing constant
/// biases. Between samples the signals are the cubic through the four nearest samples; one RK4 step
/// per interval on q' = q (0, w) / 2, v' = R f + g, p' = v. Written independently of the simulator.
inline NavState integrate(const std::vector<ImuRecord>& samples, size_t first, size_t last, NavState x,
                          const Eigen::Vector3d& bias_gyro, const Eigen::Vector3d& bias_accel, double gravity) {
  const Eigen::Vector3d g(0.0, 0.0, -gravity);
  auto gyro = [&](size_t k) { return Eigen::Vector3d(samples[k].measured.gyro - bias_gyro); };
  auto accel = [&](size_t k) { return Eigen::Vector3d(samples[k].measured.accel - bias_accel); };
  struct Deriv {
    Eigen::Vector4d dq;
    Eigen::Vector3d dv, dp;
  };
  auto f = [&](const Eigen::Vector4d& qc, const Eigen::Vector3d& v, const Eigen::Vector3d& w, const Eigen::Vector3d& a) {
    const Eigen::Quaterniond q(qc[3], qc[0], qc[1], qc[2]);
    const Eigen::Quaterniond dq = q * Eigen::Quaterniond(0.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z());
    return Deriv{Eigen::Vector4d(dq.x(), dq.y(), dq.z(), dq.w()), q.normalized() * a + g, v};
  };
  for (size_t k = first; k < last; ++k) {
    const double dt = (samples[k + 1].t_true - samples[k].t_true).seconds();
    const size_t km = k > 0 ? k - 1 : k, kp = k + 2 < samples.size() ? k + 2 : k + 1;
    // Cubic (Lagrange) midpoint from samples k-1, k, k+1, k+2: (-f0 + 9 f1 + 9 f2 - f3) / 16.
    const Eigen::Vector3d w_mid = (-gyro(km) + 9.0 * gyro(k) + 9.0 * gyro(k + 1) - gyro(kp)) / 16.0;
    const Eigen::Vector3d a_mid = (-accel(km) + 9.0 * accel(k) + 9.0 * accel(k + 1) - accel(kp)) / 16.0;
    const Eigen::Vector4d q0(x.q.x(), x.q.y(), x.q.z(), x.q.w());
    const Deriv k1 = f(q0, x.v, gyro(k), accel(k));
    const Deriv k2 = f(q0 + 0.5 * dt * k1.dq, x.v + 0.5 * dt * k1.dv, w_mid, a_mid);
    const Deriv k3 = f(q0 + 0.5 * dt * k2.dq, x.v + 0.5 * dt * k2.dv, w_mid, a_mid);
    const Deriv k4 = f(q0 + dt * k3.dq, x.v + dt * k3.dv, gyro(k + 1), accel(k + 1));
    const Eigen::Vector4d q1 = q0 + dt / 6.0 * (k1.dq + 2.0 * k2.dq + 2.0 * k3.dq + k4.dq);
    x.p += dt / 6.0 * (k1.dp + 2.0 * k2.dp + 2.0 * k3.dp + k4.dp);
    x.v += dt / 6.0 * (k1.dv + 2.0 * k2.dv + 2.0 * k3.dv + k4.dv);
    x.q = Eigen::Quaterniond(q1[3], q1[0], q1[1], q1[2]).normalized();
  }
  return x;
}

inline NavState true_state(const Trajectory& traj, Time t) {
  const KinematicState k = traj.evaluate(t);
  return {k.T_world_body.q, k.v_world, k.T_world_body.p};
}

inline double rotation_error(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return lie::log_quat(a.conjugate() * b).norm();
}

/// Distances of the points of `cloud` (lidar frame, stamp in the lidar clock) to the world, each
/// moved by the pose `pose_at(t_body)` at its own time.
template <class PoseAt>
std::vector<double> point_distances(const World& world, const PointCloud& cloud, const SimLidarOptions& lidar,
                                    PoseAt&& pose_at) {
  std::vector<double> d;
  d.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Time t_body = cloud.point_time(i) + lidar.time_offset;
    const Pose T_world_lidar = pose_at(t_body) * lidar.T_body_lidar;
    d.push_back(world.distance(T_world_lidar * cloud.points[i].xyz_d(), 1.0));
  }
  return d;
}

}  // namespace slict::sim::testing
