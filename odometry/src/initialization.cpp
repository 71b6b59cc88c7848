#include "initialization.hpp"

#include <cmath>

namespace slict::odometry {

InitResult initialize_from_imu(const std::vector<ImuSample>& imu, Time t0, const InitOptions& options, double gravity) {
  InitResult r;
  r.state.stamp = t0;
  const Time t1 = t0 + options.duration;
  std::vector<const ImuSample*> used;
  for (const ImuSample& s : imu) {
    if (s.stamp >= t0 && s.stamp <= t1) used.push_back(&s);
  }
  if (used.empty() && !imu.empty()) used.push_back(&imu.front());
  if (used.empty()) return r;
  const double n = static_cast<double>(used.size());
  for (const ImuSample* s : used) {
    r.mean_gyro += s->gyro / n;
    r.mean_accel += s->accel / n;
  }
  double gyro_spread = 0, accel_spread = 0;
  for (const ImuSample* s : used) {
    gyro_spread = std::max(gyro_spread, (s->gyro - r.mean_gyro).norm());
    accel_spread = std::max(accel_spread, (s->accel - r.mean_accel).norm());
  }
  r.is_static = used.size() >= 3 && r.mean_gyro.norm() < options.static_gyro_max &&
                gyro_spread < options.static_gyro_max &&
                std::abs(r.mean_accel.norm() - gravity) < options.static_accel_max &&
                accel_spread < options.static_accel_max;
  // The specific force of a body at rest points up: R_world_body a_body = +z.
  r.state.q_world_body = Eigen::Quaterniond::FromTwoVectors(r.mean_accel.normalized(), Eigen::Vector3d::UnitZ());
  if (r.is_static) r.state.bias_gyro = r.mean_gyro;
  return r;
}

}  // namespace slict::odometry
