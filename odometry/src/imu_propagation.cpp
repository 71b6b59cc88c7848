// IMU propagation forward and backward (imu_propagation.hpp, paper Sec. III-B).
#include "slict/odometry/imu_propagation.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "slict/interfaces/lie.hpp"

namespace slict::odometry {
namespace {

Status check_samples(std::span<const ImuSample> imu) {
  if (imu.empty()) return make_error(ErrorCode::kInvalidArgument, "imu propagation: no IMU samples");
  for (size_t i = 0; i < imu.size(); ++i) {
    if (!imu[i].gyro.allFinite() || !imu[i].accel.allFinite()) {
      return make_error(ErrorCode::kInvalidArgument,
                        "imu propagation: sample " + std::to_string(i) + " at " + imu[i].stamp.to_string() +
                            " is not finite");
    }
    if (i > 0 && imu[i].stamp <= imu[i - 1].stamp) {
      return make_error(ErrorCode::kInvalidArgument,
                        "imu propagation: sample stamps not strictly increasing at index " + std::to_string(i) +
                            " (" + imu[i - 1].stamp.to_string() + " then " + imu[i].stamp.to_string() + ")");
    }
  }
  return ok_status();
}

// The piecewise-linear signal at t, the nearest sample held outside the samples' span.
ImuSample signal_at(std::span<const ImuSample> imu, Time t) {
  ImuSample s;
  if (t <= imu.front().stamp) {
    s = imu.front();
  } else if (t >= imu.back().stamp) {
    s = imu.back();
  } else {
    const auto b = std::upper_bound(imu.begin(), imu.end(), t, [](Time x, const ImuSample& y) { return x < y.stamp; });
    s = interpolate_imu(*(b - 1), *b, t);
  }
  s.stamp = t;
  return s;
}

// Longest step between consecutive samples overlapping (t0, t1), an uncovered end counting as a step.
Duration longest_step(std::span<const ImuSample> imu, Time t0, Time t1) {
  Duration longest;
  if (imu.front().stamp > t0) longest = std::min(imu.front().stamp, t1) - t0;
  if (imu.back().stamp < t1) longest = std::max(longest, t1 - std::max(imu.back().stamp, t0));
  for (size_t i = 1; i < imu.size(); ++i) {
    if (imu[i].stamp > t0 && imu[i - 1].stamp < t1) longest = std::max(longest, imu[i].stamp - imu[i - 1].stamp);
  }
  return longest;
}

// The step's body rate (bias removed).
Eigen::Vector3d step_rate(const NavState& x, const ImuSample& a, const ImuSample& b, IntegrationScheme scheme) {
  const Eigen::Vector3d gyro = scheme == IntegrationScheme::kEuler ? a.gyro : 0.5 * (a.gyro + b.gyro);
  return gyro - x.bias_gyro;
}

// The step's world acceleration from the rotations at its start, middle and end.
Eigen::Vector3d step_acceleration(const Eigen::Quaterniond& q_a, const Eigen::Quaterniond& q_mid,
                                  const Eigen::Quaterniond& q_b, const ImuSample& a, const ImuSample& b,
                                  const Eigen::Vector3d& bias_accel, const PropagationOptions& options) {
  Eigen::Vector3d acc = q_a * (a.accel - bias_accel);  // kEuler
  if (options.scheme == IntegrationScheme::kMidpoint) {
    acc = q_mid * (0.5 * (a.accel + b.accel) - bias_accel);
  } else if (options.scheme == IntegrationScheme::kTrapezoid) {
    acc = 0.5 * (acc + q_b * (b.accel - bias_accel));
  }
  return acc + options.gravity_world();
}

Result<Propagation> finish(std::vector<NavState> states, std::span<const ImuSample> imu, Time t0, Time t1,
                           bool covers) {
  std::vector<StampedPose> poses;
  poses.reserve(states.size());
  for (const NavState& x : states) poses.push_back(StampedPose{x.stamp, x.T_world_body()});
  SLICT_ASSIGN_OR_RETURN(PoseTrajectory trajectory, PoseTrajectory::create(std::move(poses)));
  Propagation out;
  out.states = std::move(states);
  out.T_world_body = std::move(trajectory);
  out.imu_covers_interval = covers;
  out.longest_imu_step = longest_step(imu, t0, t1);
  return out;
}

}  // namespace

void PropagationOptions::describe(FieldVisitor& v) {
  v.choice_enum("scheme", scheme, {"euler", "midpoint", "trapezoid"},
                "step discretisation: euler (first order), midpoint (mean sample rotated at the step's middle, as "
                "the preintegration; second order) or trapezoid (each end's sample rotated at its end; second order)");
  v.field("gravity", gravity, Range::closed(0.0, 20.0), "m/s^2; g_world = (0, 0, -gravity)");
}

Status PropagationOptions::validate() const {
  if (!(gravity >= 0.0 && gravity <= 20.0)) {
    return make_error(ErrorCode::kInvalidArgument, "gravity: must be in [0, 20] m/s^2, got " + std::to_string(gravity));
  }
  return ok_status();
}

ImuSample interpolate_imu(const ImuSample& a, const ImuSample& b, Time t) {
  const double s = static_cast<double>((t - a.stamp).ns()) / static_cast<double>((b.stamp - a.stamp).ns());
  ImuSample out;
  out.stamp = t;
  out.gyro = (1.0 - s) * a.gyro + s * b.gyro;
  out.accel = (1.0 - s) * a.accel + s * b.accel;
  return out;
}

Result<std::vector<ImuSample>> imu_knots(std::span<const ImuSample> imu, Time t0, Time t1, bool* covers) {
  if (t1 < t0) {
    return make_error(ErrorCode::kInvalidArgument,
                      "imu propagation: interval end " + t1.to_string() + " is before its start " + t0.to_string());
  }
  SLICT_RETURN_IF_ERROR(check_samples(imu));
  if (covers != nullptr) *covers = imu.front().stamp <= t0 && imu.back().stamp >= t1;
  std::vector<ImuSample> knots;
  knots.push_back(signal_at(imu, t0));
  for (const ImuSample& s : imu) {
    if (s.stamp > t0 && s.stamp < t1) knots.push_back(s);
  }
  if (t1 > t0) knots.push_back(signal_at(imu, t1));
  return knots;
}

NavState propagate_step(const NavState& x, const ImuSample& a, const ImuSample& b, const PropagationOptions& options) {
  const double dt = (b.stamp - a.stamp).seconds();
  NavState y = x;
  y.stamp = b.stamp;
  const Eigen::Vector3d rate = step_rate(x, a, b, options.scheme);
  y.q_world_body = (x.q_world_body * lie::exp_quat(rate * dt)).normalized();
  const Eigen::Quaterniond q_mid = x.q_world_body * lie::exp_quat(0.5 * rate * dt);
  const Eigen::Vector3d acc = step_acceleration(x.q_world_body, q_mid, y.q_world_body, a, b, x.bias_accel, options);
  y.v_world = x.v_world + acc * dt;
  y.p_world_body = x.p_world_body + x.v_world * dt + 0.5 * acc * dt * dt;
  return y;
}

NavState propagate_step_back(const NavState& x, const ImuSample& a, const ImuSample& b,
                             const PropagationOptions& options) {
  const double dt = (b.stamp - a.stamp).seconds();
  NavState y = x;
  y.stamp = a.stamp;
  const Eigen::Vector3d rate = step_rate(x, a, b, options.scheme);
  y.q_world_body = (x.q_world_body * lie::exp_quat(-rate * dt)).normalized();
  const Eigen::Quaterniond q_mid = x.q_world_body * lie::exp_quat(-0.5 * rate * dt);
  const Eigen::Vector3d acc = step_acceleration(y.q_world_body, q_mid, x.q_world_body, a, b, x.bias_accel, options);
  y.v_world = x.v_world - acc * dt;
  y.p_world_body = x.p_world_body - y.v_world * dt - 0.5 * acc * dt * dt;
  return y;
}

Result<Propagation> propagate_forward(const NavState& start, std::span<const ImuSample> imu, Time t_end,
                                      const PropagationOptions& options) {
  bool covers = false;
  SLICT_ASSIGN_OR_RETURN(const std::vector<ImuSample> knots, imu_knots(imu, start.stamp, t_end, &covers));
  std::vector<NavState> states;
  states.reserve(knots.size());
  states.push_back(start);
  for (size_t i = 1; i < knots.size(); ++i) states.push_back(propagate_step(states.back(), knots[i - 1], knots[i], options));
  return finish(std::move(states), imu, start.stamp, t_end, covers);
}

Result<Propagation> propagate_backward(const NavState& end, std::span<const ImuSample> imu, Time t_start,
                                       const PropagationOptions& options) {
  bool covers = false;
  SLICT_ASSIGN_OR_RETURN(const std::vector<ImuSample> knots, imu_knots(imu, t_start, end.stamp, &covers));
  std::vector<NavState> states;
  states.reserve(knots.size());
  states.push_back(end);
  for (size_t i = knots.size() - 1; i > 0; --i) {
    states.push_back(propagate_step_back(states.back(), knots[i - 1], knots[i], options));
  }
  std::reverse(states.begin(), states.end());
  return finish(std::move(states), imu, t_start, end.stamp, covers);
}

}  // namespace slict::odometry
