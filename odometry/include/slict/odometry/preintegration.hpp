#pragma once
// On-manifold IMU preintegration between two state instants (METHOD.md step 6; Forster et al.,
// "On-Manifold Preintegration for Real-Time Visual-Inertial Odometry", T-RO 2017), with first-order bias
// Jacobians and covariance propagation. The IMU is the body frame.
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "slict/interfaces/time.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/odometry/state.hpp"

namespace slict::odometry {

struct ImuNoise {
  double gyro_noise = 1.7e-4;              // rad/s/sqrt(Hz)
  double accel_noise = 2.0e-3;             // m/s^2/sqrt(Hz)
  double gyro_bias_random_walk = 1.0e-5;   // rad/s^2/sqrt(Hz)
  double accel_bias_random_walk = 1.0e-4;  // m/s^3/sqrt(Hz)
};

/// Residual order: rotation (3), velocity (3), position (3), gyro bias (3), accel bias (3).
enum : int { kResR = 0, kResV = 3, kResP = 6, kResBg = 9, kResBa = 12 };

class Preintegration {
 public:
  using Mat3 = Eigen::Matrix3d;
  using Vec3 = Eigen::Vector3d;
  using Mat15 = Eigen::Matrix<double, 15, 15>;

  /// Starts an empty preintegration at `t0` around the bias linearisation point.
  Preintegration(Time t0, const Vec3& bias_gyro, const Vec3& bias_accel, const ImuNoise& noise);

  /// Integrates the IMU samples in `samples` (time-ordered) over [t0, t1]: samples are linearly
  /// interpolated at the interval ends, so samples before t0 and after t1 may be given.
  /// Requires at least one sample at or before t0 and one at or after t1 (returns false otherwise).
  bool integrate(const std::vector<ImuSample>& samples, Time t1);

  /// Re-integrates the stored measurements with a new bias linearisation point.
  void repropagate(const Vec3& bias_gyro, const Vec3& bias_accel);

  /// Predicted state at t1 from `x0` (with the preintegration's first-order bias correction).
  NavState predict(const NavState& x0, const Vec3& gravity_world) const;

  /// The 15-vector residual r(X_i, X_j) of the preintegration factor (unweighted).
  Eigen::Matrix<double, 15, 1> residual(const NavState& xi, const NavState& xj, const Vec3& gravity_world) const;

  Time t0() const { return t0_; }
  Time t1() const { return t1_; }
  double dt() const { return dt_; }
  const Mat3& delta_R() const { return dR_; }
  const Vec3& delta_v() const { return dv_; }
  const Vec3& delta_p() const { return dp_; }
  const Mat3& dR_dbg() const { return dR_dbg_; }
  const Mat3& dv_dbg() const { return dv_dbg_; }
  const Mat3& dv_dba() const { return dv_dba_; }
  const Mat3& dp_dbg() const { return dp_dbg_; }
  const Mat3& dp_dba() const { return dp_dba_; }
  const Vec3& bias_gyro() const { return bg_; }
  const Vec3& bias_accel() const { return ba_; }
  /// Covariance of (dR, dv, dp, bg, ba) in the residual order.
  const Mat15& covariance() const { return cov_; }
  /// Upper-triangular square root of the information: r_weighted = sqrt_information() * r.
  Mat15 sqrt_information() const;

  /// Bias-corrected preintegrated rotation for biases (bg).
  Mat3 corrected_delta_R(const Vec3& bg) const;

 private:
  struct Step {
    double dt;
    Vec3 gyro;
    Vec3 accel;
  };
  void reset();
  void step(const Step& s);

  Time t0_, t1_;
  Vec3 bg_, ba_;
  ImuNoise noise_;
  std::vector<Step> steps_;
  double dt_ = 0;
  Mat3 dR_;
  Vec3 dv_, dp_;
  Mat3 dR_dbg_, dv_dbg_, dv_dba_, dp_dbg_, dp_dba_;
  Mat15 cov_;
};

}  // namespace slict::odometry
