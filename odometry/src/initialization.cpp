#include "initialization.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace slict::odometry {
namespace {

struct Moments {
  size_t n = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // means
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
  double gyro_spread = 0;   // largest distance of a sample from the mean
  double accel_spread = 0;
};

/// Moments of the samples in [t0, t1] (both included), imu sorted by time.
Moments moments(const std::vector<ImuSample>& imu, Time t0, Time t1) {
  Moments m;
  auto first = std::lower_bound(imu.begin(), imu.end(), t0, [](const ImuSample& s, Time t) { return s.stamp < t; });
  auto last = std::upper_bound(first, imu.end(), t1, [](Time t, const ImuSample& s) { return t < s.stamp; });
  m.n = static_cast<size_t>(last - first);
  if (m.n == 0) return m;
  const double n = static_cast<double>(m.n);
  for (auto it = first; it != last; ++it) {
    m.gyro += it->gyro / n;
    m.accel += it->accel / n;
  }
  for (auto it = first; it != last; ++it) {
    m.gyro_spread = std::max(m.gyro_spread, (it->gyro - m.gyro).norm());
    m.accel_spread = std::max(m.accel_spread, (it->accel - m.accel).norm());
  }
  return m;
}

}  // namespace

double noise_density_at_rest(const std::vector<Eigen::Vector3d>& samples, double span_seconds) {
  const size_t n = samples.size();
  if (n < kMinNoiseSamples || !(span_seconds > 0)) return 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& s : samples) mean += s;
  mean /= static_cast<double>(n);
  double sum_sq = 0;  // over the three axes
  for (const Eigen::Vector3d& s : samples) sum_sq += (s - mean).squaredNorm();
  const double variance = sum_sq / (3.0 * static_cast<double>(n - 1));
  const double dt = span_seconds / static_cast<double>(n - 1);
  return std::sqrt(variance * dt);
}

NoiseAtRest noise_at_rest(const std::vector<ImuSample>& imu, Time t0, Time t1) {
  NoiseAtRest out;
  auto first = std::lower_bound(imu.begin(), imu.end(), t0, [](const ImuSample& s, Time t) { return s.stamp < t; });
  auto last = std::upper_bound(first, imu.end(), t1, [](Time t, const ImuSample& s) { return t < s.stamp; });
  if (last - first < 2) return out;
  std::vector<Eigen::Vector3d> gyro, accel;
  for (auto it = first; it != last; ++it) {
    gyro.push_back(it->gyro);
    accel.push_back(it->accel);
  }
  const double span = (std::prev(last)->stamp - first->stamp).seconds();
  out.gyro = noise_density_at_rest(gyro, span);
  out.accel = noise_density_at_rest(accel, span);
  return out;
}

ImuNoise with_noise_floor(const ImuNoise& configured, const NoiseAtRest& at_rest, double ratio) {
  ImuNoise out = configured;
  if (ratio > 0.0 && at_rest.gyro > ratio * configured.gyro_noise) out.gyro_noise = at_rest.gyro;
  if (ratio > 0.0 && at_rest.accel > ratio * configured.accel_noise) out.accel_noise = at_rest.accel;
  return out;
}

bool is_static_start(const std::vector<ImuSample>& imu, Time t0, const InitOptions& options, double gravity) {
  const Moments m = moments(imu, t0, t0 + options.duration);
  return m.n >= 3 && m.gyro.norm() < options.static_gyro_max && m.gyro_spread < options.static_gyro_max &&
         std::abs(m.accel.norm() - gravity) < options.static_accel_max && m.accel_spread < options.static_accel_max;
}

StillSpan still_span(const std::vector<ImuSample>& imu, Time t0, Duration interval, const InitOptions& options,
                     const ImuNoise& noise) {
  StillSpan span;
  span.end = t0 + options.duration;
  if (imu.empty() || interval <= Duration::nanoseconds(0)) return span;
  Moments so_far = moments(imu, t0, span.end);
  const Time newest = imu.back().stamp;
  Duration stretch = interval;  // grows over intervals without a sample (a slow or jittery IMU)
  while (span.end + stretch <= newest) {
    // The stretch (end, end + stretch]: the sample at `end` belongs to the span already.
    const Moments block = moments(imu, span.end + Duration::nanoseconds(1), span.end + stretch);
    if (block.n == 0) {
      if (stretch >= interval * kStillGapIntervals) {
        span.stopped = true;  // an IMU gap: judge no further
        return span;
      }
      stretch = stretch + interval;
      continue;
    }
    const double T = stretch.seconds();
    const double gyro_tol = options.still_sigmas * noise.gyro_noise / std::sqrt(T);
    const double accel_tol = options.still_sigmas * noise.accel_noise / std::sqrt(T);
    const bool still = (block.gyro - so_far.gyro).norm() < gyro_tol &&
                       (block.accel - so_far.accel).norm() < accel_tol &&
                       block.gyro_spread < options.static_gyro_max && block.accel_spread < options.static_accel_max;
    if (!still) {
      span.moved = true;
      return span;
    }
    const double na = static_cast<double>(so_far.n), nb = static_cast<double>(block.n);
    so_far.gyro = (na * so_far.gyro + nb * block.gyro) / (na + nb);
    so_far.accel = (na * so_far.accel + nb * block.accel) / (na + nb);
    so_far.n += block.n;
    span.end = span.end + stretch;
    stretch = interval;
  }
  return span;
}

InitResult initialize_from_imu(const std::vector<ImuSample>& imu, Time t0, Time t1, const InitOptions& options,
                               double gravity) {
  InitResult r;
  r.state.stamp = t0;
  r.span_end = t1;
  Moments m = moments(imu, t0, t1);
  if (m.n == 0 && !imu.empty()) {
    m = moments(imu, imu.front().stamp, imu.front().stamp);
    r.span_end = imu.front().stamp;
  }
  if (m.n == 0) return r;
  r.samples = m.n;
  r.mean_gyro = m.gyro;
  r.mean_accel = m.accel;
  r.is_static = is_static_start(imu, t0, options, gravity);
  // The specific force of a body at rest points up: R_world_body a_body = +z.
  r.state.q_world_body = Eigen::Quaterniond::FromTwoVectors(r.mean_accel.normalized(), Eigen::Vector3d::UnitZ());
  if (r.is_static) {
    r.state.bias_gyro = r.mean_gyro;
    r.state.bias_accel = r.mean_accel.normalized() * (r.mean_accel.norm() - gravity);
    const NoiseAtRest at_rest = noise_at_rest(imu, t0, t1);
    r.gyro_noise_at_rest = at_rest.gyro;
    r.accel_noise_at_rest = at_rest.accel;
  }
  return r;
}

}  // namespace slict::odometry
