#include "slict/odometry/preintegration.hpp"

#include <Eigen/Cholesky>

#include "slict/interfaces/lie.hpp"

namespace slict::odometry {

using lie::exp_so3;
using lie::hat;
using lie::log_so3;
using lie::right_jacobian;
using lie::right_jacobian_inv;

namespace {

ImuSample lerp(const ImuSample& a, const ImuSample& b, Time t) {
  const double span = static_cast<double>((b.stamp - a.stamp).ns());
  const double s = span > 0 ? static_cast<double>((t - a.stamp).ns()) / span : 0.0;
  ImuSample out;
  out.stamp = t;
  out.gyro = (1 - s) * a.gyro + s * b.gyro;
  out.accel = (1 - s) * a.accel + s * b.accel;
  return out;
}

}  // namespace

Preintegration::Preintegration(Time t0, const Vec3& bias_gyro, const Vec3& bias_accel, const ImuNoise& noise)
    : t0_(t0), t1_(t0), bg_(bias_gyro), ba_(bias_accel), noise_(noise) {
  reset();
}

void Preintegration::reset() {
  dt_ = 0;
  dR_.setIdentity();
  dv_.setZero();
  dp_.setZero();
  dR_dbg_.setZero();
  dv_dbg_.setZero();
  dv_dba_.setZero();
  dp_dbg_.setZero();
  dp_dba_.setZero();
  cov_.setZero();
}

bool Preintegration::integrate(const std::vector<ImuSample>& samples, Time t1) {
  if (samples.empty() || samples.front().stamp > t0_ || samples.back().stamp < t1 || t1 <= t0_) return false;
  steps_.clear();
  reset();
  // Piecewise-linear IMU signal; one midpoint step per interval between consecutive knots in [t0, t1].
  size_t k = 0;
  while (k + 1 < samples.size() && samples[k + 1].stamp <= t0_) ++k;
  ImuSample prev = lerp(samples[k], samples[std::min(k + 1, samples.size() - 1)], t0_);
  for (size_t j = k + 1; j < samples.size() && prev.stamp < t1; ++j) {
    const ImuSample next = samples[j].stamp <= t1 ? samples[j] : lerp(samples[j - 1], samples[j], t1);
    const double dt = (next.stamp - prev.stamp).seconds();
    if (dt > 0) step(Step{dt, 0.5 * (prev.gyro + next.gyro), 0.5 * (prev.accel + next.accel)});
    prev = next;
  }
  t1_ = t1;
  return true;
}

void Preintegration::repropagate(const Vec3& bias_gyro, const Vec3& bias_accel) {
  bg_ = bias_gyro;
  ba_ = bias_accel;
  const std::vector<Step> steps = std::move(steps_);
  steps_.clear();
  reset();
  for (const Step& s : steps) step(s);
}

void Preintegration::step(const Step& s) {
  steps_.push_back(s);
  const double dt = s.dt;
  const Vec3 w = s.gyro - bg_;
  const Vec3 a = s.accel - ba_;
  const Mat3 dRk = exp_so3(w * dt);
  const Mat3 Jr = right_jacobian(w * dt);
  // Midpoint rule: the specific force of the step acts at the step's mid rotation (second order in dt).
  const Mat3 dRm = dR_ * exp_so3(0.5 * w * dt);
  const Mat3 dRm_dbg = exp_so3(0.5 * w * dt).transpose() * dR_dbg_ - right_jacobian(0.5 * w * dt) * (0.5 * dt);
  const Mat3 a_hat = hat(a);

  // Covariance of (theta, v, p) and the bias blocks (random walk).
  Eigen::Matrix<double, 9, 9> A = Eigen::Matrix<double, 9, 9>::Identity();
  A.block<3, 3>(0, 0) = dRk.transpose();
  A.block<3, 3>(3, 0) = -dRm * a_hat * dt;
  A.block<3, 3>(6, 0) = -0.5 * dRm * a_hat * dt * dt;
  A.block<3, 3>(6, 3) = Mat3::Identity() * dt;
  Eigen::Matrix<double, 9, 3> Bg = Eigen::Matrix<double, 9, 3>::Zero();
  Eigen::Matrix<double, 9, 3> Ba = Eigen::Matrix<double, 9, 3>::Zero();
  Bg.block<3, 3>(0, 0) = Jr * dt;
  Ba.block<3, 3>(3, 0) = dRm * dt;
  Ba.block<3, 3>(6, 0) = 0.5 * dRm * dt * dt;
  // Continuous white noise integrated over the step. Gyro: Cov[theta] = sg^2 dt (through Jr). Accel, in
  // the (isotropic, so rotation-free) preintegration frame: Cov[v] = sa^2 dt, Cov[p, v] = sa^2 dt^2 / 2,
  // Cov[p] = sa^2 dt^3 / 3. The exact dt^3/3 (not the (dt^2/2)^2 / dt of a noise sample held over the step)
  // keeps the (v, p) block full rank when an interval holds a single step: with one IMU sample per state
  // interval (a 10 Hz IMU) a held sample would tie p to v with infinite information.
  const double var_g = noise_.gyro_noise * noise_.gyro_noise / dt;
  const double sa2 = noise_.accel_noise * noise_.accel_noise;
  Eigen::Matrix<double, 9, 9> Q = var_g * Bg * Bg.transpose();
  Q.block<3, 3>(3, 3) += Mat3::Identity() * (sa2 * dt);
  Q.block<3, 3>(3, 6) += Mat3::Identity() * (sa2 * dt * dt / 2.0);
  Q.block<3, 3>(6, 3) += Mat3::Identity() * (sa2 * dt * dt / 2.0);
  Q.block<3, 3>(6, 6) += Mat3::Identity() * (sa2 * dt * dt * dt / 3.0);
  const Eigen::Matrix<double, 9, 9> P = cov_.topLeftCorner<9, 9>();
  cov_.topLeftCorner<9, 9>() = A * P * A.transpose() + Q;
  cov_.block<3, 3>(9, 9) += Mat3::Identity() * noise_.gyro_bias_random_walk * noise_.gyro_bias_random_walk * dt;
  cov_.block<3, 3>(12, 12) += Mat3::Identity() * noise_.accel_bias_random_walk * noise_.accel_bias_random_walk * dt;

  // Bias Jacobians (uses the values before this step's update). d(dRm a)/dbg = -dRm [a]x dRm_dbg.
  dp_dba_ += dv_dba_ * dt - 0.5 * dRm * dt * dt;
  dp_dbg_ += dv_dbg_ * dt - 0.5 * dRm * a_hat * dRm_dbg * dt * dt;
  dv_dba_ -= dRm * dt;
  dv_dbg_ -= dRm * a_hat * dRm_dbg * dt;
  dR_dbg_ = dRk.transpose() * dR_dbg_ - Jr * dt;

  // Preintegrated measurements.
  dp_ += dv_ * dt + 0.5 * dRm * a * dt * dt;
  dv_ += dRm * a * dt;
  dR_ = dR_ * dRk;
  dt_ += dt;
}

Preintegration::Mat3 Preintegration::corrected_delta_R(const Vec3& bg) const {
  return dR_ * exp_so3(dR_dbg_ * (bg - bg_));
}

NavState Preintegration::predict(const NavState& x0, const Vec3& g) const {
  const Vec3 dbg = x0.bias_gyro - bg_;
  const Vec3 dba = x0.bias_accel - ba_;
  const Mat3 Ri = x0.q_world_body.toRotationMatrix();
  NavState x1 = x0;
  x1.stamp = t1_;
  x1.q_world_body = Eigen::Quaterniond(Ri * corrected_delta_R(x0.bias_gyro)).normalized();
  x1.v_world = x0.v_world + g * dt_ + Ri * (dv_ + dv_dbg_ * dbg + dv_dba_ * dba);
  x1.p_world_body = x0.p_world_body + x0.v_world * dt_ + 0.5 * g * dt_ * dt_ + Ri * (dp_ + dp_dbg_ * dbg + dp_dba_ * dba);
  return x1;
}

Eigen::Matrix<double, 15, 1> Preintegration::residual(const NavState& xi, const NavState& xj, const Vec3& g) const {
  const Vec3 dbg = xi.bias_gyro - bg_;
  const Vec3 dba = xi.bias_accel - ba_;
  const Mat3 Ri = xi.q_world_body.toRotationMatrix();
  const Mat3 Rj = xj.q_world_body.toRotationMatrix();
  Eigen::Matrix<double, 15, 1> r;
  r.segment<3>(kResR) = log_so3(corrected_delta_R(xi.bias_gyro).transpose() * Ri.transpose() * Rj);
  r.segment<3>(kResV) = Ri.transpose() * (xj.v_world - xi.v_world - g * dt_) - (dv_ + dv_dbg_ * dbg + dv_dba_ * dba);
  r.segment<3>(kResP) = Ri.transpose() * (xj.p_world_body - xi.p_world_body - xi.v_world * dt_ - 0.5 * g * dt_ * dt_) -
                        (dp_ + dp_dbg_ * dbg + dp_dba_ * dba);
  r.segment<3>(kResBg) = xj.bias_gyro - xi.bias_gyro;
  r.segment<3>(kResBa) = xj.bias_accel - xi.bias_accel;
  return r;
}

Preintegration::Mat15 Preintegration::sqrt_information() const {
  // Regularise tiny variances (a very short interval) so the information stays finite.
  Mat15 cov = cov_;
  cov.diagonal().array() += 1e-12;
  const Mat15 info = cov.inverse();
  const Eigen::LLT<Mat15> llt(0.5 * (info + info.transpose()));
  return llt.matrixL().transpose();
}

}  // namespace slict::odometry
