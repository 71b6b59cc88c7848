#pragma once
// IMU propagation, forward and backward (METHOD.md step 2, paper Sec. III-B): from a state at t0 to t1 (or
// from a state at t1 back to t0), one step per interval [tau_i, tau_i+1] between consecutive IMU knots (the
// IMU signal is piecewise linear between samples and interpolated at t0 and t1), on-manifold:
//   R_i+1 = R_i Exp((w - b_g) dt)
//   v_i+1 = v_i + a dt,   p_i+1 = p_i + v_i dt + 1/2 a dt^2,   a = world acceleration of the step,
// with w = (w_i + w_i+1)/2 and a_m = (a_i + a_i+1)/2 the means of the interval's two knots:
//   kMidpoint  (default) a = R_i Exp((w - b_g) dt/2) (a_m - b_a) + g: the specific force rotated at the
//              step's middle, the discretisation of Preintegration (preintegration.hpp); second order;
//   kTrapezoid a = (R_i (a_i - b_a) + R_i+1 (a_i+1 - b_a))/2 + g: second order;
//   kEuler     w = w_i, a = R_i (a_i - b_a) + g: first order.
// The backward step is the exact inverse of the forward one, so forward then backward returns the start
// state up to rounding. The IMU is the body frame (state.hpp); g_world = (0, 0, -gravity).
#include <span>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/options.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/odometry/pose_trajectory.hpp"
#include "slict/odometry/state.hpp"

namespace slict::odometry {

enum class IntegrationScheme { kEuler = 0, kMidpoint = 1, kTrapezoid = 2 };

struct PropagationOptions final : Options {
  IntegrationScheme scheme = IntegrationScheme::kMidpoint;
  double gravity = 9.80665;  // m/s^2

  void describe(FieldVisitor& v) override;
  Status validate() const override;
  Eigen::Vector3d gravity_world() const { return {0.0, 0.0, -gravity}; }
};

/// The IMU states from t0 to t1: at t0, at every sample stamp strictly inside (t0, t1), and at t1,
/// in increasing time (also for backward propagation), with their poses for interpolation.
struct Propagation {
  std::vector<NavState> states;
  PoseTrajectory T_world_body;
  /// False when the samples do not reach t0 or t1: the nearest sample was held constant there.
  bool imu_covers_interval = true;
  /// Longest step between consecutive IMU samples used (an uncovered end counts as a step).
  Duration longest_imu_step;
};

/// Linear interpolation of two samples at t (a.stamp < b.stamp; t may lie outside, then it extrapolates).
ImuSample interpolate_imu(const ImuSample& a, const ImuSample& b, Time t);

/// The piecewise-linear IMU signal at t0, at every sample strictly inside (t0, t1), and at t1. Samples must
/// be strictly increasing in time and finite; outside their span the nearest sample is held (reported in
/// `covers`). Fails on no samples, t1 < t0, unsorted or non-finite samples.
Result<std::vector<ImuSample>> imu_knots(std::span<const ImuSample> imu, Time t0, Time t1, bool* covers = nullptr);

/// One step of the chosen scheme over [a.stamp, b.stamp] (the knots at the ends of the interval).
NavState propagate_step(const NavState& x, const ImuSample& a, const ImuSample& b, const PropagationOptions& options);
/// Its inverse: the state at a.stamp from the state at b.stamp.
NavState propagate_step_back(const NavState& x, const ImuSample& a, const ImuSample& b,
                             const PropagationOptions& options);

/// From `start` (at start.stamp) forward to t_end >= start.stamp.
Result<Propagation> propagate_forward(const NavState& start, std::span<const ImuSample> imu, Time t_end,
                                      const PropagationOptions& options);
/// From `end` (at end.stamp) backward to t_start <= end.stamp.
Result<Propagation> propagate_backward(const NavState& end, std::span<const ImuSample> imu, Time t_start,
                                       const PropagationOptions& options);

}  // namespace slict::odometry
