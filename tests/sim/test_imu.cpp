// The IMU agrees with the ground truth: noise-free samples integrated from a true state reproduce the
// trajectory; noisy samples integrated over 1 s windows land as far off as the noise explains.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_test_util.hpp"

namespace slict::sim {
namespace {

using testing::create;
using testing::integrate;
using testing::NavState;
using testing::rotation_error;
using testing::short_scenario;
using testing::true_state;

TEST(SimImu, StillAndLevelItMeasuresGravityUpAndNoRotation) {
  auto sim = create(short_scenario("urban_loop", 3.0, true));
  ASSERT_NE(sim, nullptr);
  const auto imu = sim->imu();
  ASSERT_EQ(imu.size(), 601U);  // 3 s at 200 Hz, both ends included
  const ImuRecord& r = imu[10];
  EXPECT_NEAR((r.measured.accel - Eigen::Vector3d(0, 0, 9.80665)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(r.measured.gyro.norm(), 0.0, 1e-12);
  EXPECT_EQ((imu[1].measured.stamp - imu[0].measured.stamp).ns(), 5000000);
}

/// Integrates 1 s windows of a noise-free IMU and checks the worst position, velocity and rotation
/// errors against `bound` (m, m/s, rad).
void expect_noise_free_integration_exact(const std::string& name, double rate_hz, double bound) {
  SCOPED_TRACE(name + " at " + std::to_string(rate_hz) + " Hz");
  ScenarioOptions s = short_scenario(name, 24.0, true);
  s.sensors.imu.rate_hz = rate_hz;
  auto sim = create(s);
  ASSERT_NE(sim, nullptr);
  const auto imu = sim->imu();
  const size_t window = static_cast<size_t>(rate_hz);
  double worst_p = 0, worst_r = 0, worst_v = 0;
  for (size_t k0 = 1; k0 + window + 2 < imu.size(); k0 += window) {
    const NavState x0 = true_state(sim->trajectory(), imu[k0].t_true);
    const NavState x1 = integrate(imu, k0, k0 + window, x0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                  s.sensors.imu.gravity);
    const NavState truth = true_state(sim->trajectory(), imu[k0 + window].t_true);
    worst_p = std::max(worst_p, (x1.p - truth.p).norm());
    worst_v = std::max(worst_v, (x1.v - truth.v).norm());
    worst_r = std::max(worst_r, rotation_error(x1.q, truth.q));
  }
  // Only the integrator's own error (RK4 on cubic-interpolated samples, O(dt^4)) is left.
  EXPECT_LT(worst_p, bound) << "m";
  EXPECT_LT(worst_v, bound) << "m/s";
  EXPECT_LT(worst_r, bound) << "rad";
}

TEST(SimImu, NoiseFreeSamplesIntegrateToTheTrajectory) {
  // Measured: car 200 Hz 4e-8, walking 100 Hz 2.5e-6, drone 400 Hz 6e-9 (worst of m, m/s, rad).
  expect_noise_free_integration_exact("urban_loop", 200.0, 2e-7);
  expect_noise_free_integration_exact("forest", 100.0, 1e-5);
  expect_noise_free_integration_exact("aggressive", 400.0, 5e-8);
}

TEST(SimImu, WrongGravitySignIsCaught) {
  // The same integration with gravity along +z is metres off after 1 s: the test above can fail.
  auto sim = create(short_scenario("urban_loop", 4.0, true));
  ASSERT_NE(sim, nullptr);
  const auto imu = sim->imu();
  const NavState x0 = true_state(sim->trajectory(), imu[1].t_true);
  const NavState x1 = integrate(imu, 1, 201, x0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), -9.80665);
  EXPECT_GT((x1.p - true_state(sim->trajectory(), imu[201].t_true).p).norm(), 5.0);
}

TEST(SimImu, DiscreteNoiseHasTheContinuousDensityTimesRootRate) {
  ScenarioOptions s = short_scenario("urban_loop", 50.0, false);
  s.sensors.imu.rate_hz = 400.0;
  auto sim = create(s);
  ASSERT_NE(sim, nullptr);
  const auto imu = sim->imu();
  double sg = 0, sa = 0, sbg = 0, sba = 0;
  for (size_t k = 0; k + 1 < imu.size(); ++k) {
    sg += (imu[k].measured.gyro - imu[k].gyro_true - imu[k].gyro_bias).squaredNorm();
    sa += (imu[k].measured.accel - imu[k].accel_true - imu[k].accel_bias).squaredNorm();
    sbg += (imu[k + 1].gyro_bias - imu[k].gyro_bias).squaredNorm();
    sba += (imu[k + 1].accel_bias - imu[k].accel_bias).squaredNorm();
  }
  const double n = 3.0 * static_cast<double>(imu.size() - 1);
  const SimImuOptions& o = s.sensors.imu;
  // 60000 draws: the sample standard deviations are within 2 % of sigma_c sqrt(rate) (white noise)
  // and sigma_c / sqrt(rate) (bias steps).
  EXPECT_NEAR(std::sqrt(sg / n) / (o.gyro_noise * std::sqrt(o.rate_hz)), 1.0, 0.02);
  EXPECT_NEAR(std::sqrt(sa / n) / (o.accel_noise * std::sqrt(o.rate_hz)), 1.0, 0.02);
  EXPECT_NEAR(std::sqrt(sbg / n) / (o.gyro_bias_random_walk / std::sqrt(o.rate_hz)), 1.0, 0.02);
  EXPECT_NEAR(std::sqrt(sba / n) / (o.accel_bias_random_walk / std::sqrt(o.rate_hz)), 1.0, 0.02);
}

/// Expected squared errors after integrating T seconds from the true state and bias, for white
/// noise densities (sigma_g, sigma_a) and bias walks (sigma_bg, sigma_ba), isotropic, |f| ~ g:
///   rotation   E|dtheta|^2 = 3 (sg^2 T + sbg^2 T^3 / 3)
///   position   E|dp|^2     = 3 (sa^2 T^3 / 3 + sba^2 T^5 / 20) + 2 f^2 (sg^2 T^5 / 20 + sbg^2 T^7 / 252)
/// (position from accelerometer noise integrated twice; from the attitude error, which tilts the
/// specific force f and acts on the two axes across it.)
struct ExpectedError {
  double rotation2, position2;
};

ExpectedError expected_error(const SimImuOptions& o, double T, double f) {
  const double sg2 = o.gyro_noise * o.gyro_noise, sa2 = o.accel_noise * o.accel_noise;
  const double sbg2 = o.gyro_bias_random_walk * o.gyro_bias_random_walk;
  const double sba2 = o.accel_bias_random_walk * o.accel_bias_random_walk;
  return {3.0 * (sg2 * T + sbg2 * std::pow(T, 3) / 3.0),
          3.0 * (sa2 * std::pow(T, 3) / 3.0 + sba2 * std::pow(T, 5) / 20.0) +
              2.0 * f * f * (sg2 * std::pow(T, 5) / 20.0 + sbg2 * std::pow(T, 7) / 252.0)};
}

void expect_noisy_integration_within_noise(const std::string& name) {
  SCOPED_TRACE(name);
  ScenarioOptions s = short_scenario(name, 62.0, false);
  auto sim = create(s);
  ASSERT_NE(sim, nullptr);
  const auto imu = sim->imu();
  const SimImuOptions& o = s.sensors.imu;
  const size_t window = static_cast<size_t>(o.rate_hz);
  double sum_r = 0, sum_p = 0, worst_r = 0, worst_p = 0;
  int windows = 0;
  for (size_t k0 = 1; k0 + window + 2 < imu.size(); k0 += window) {
    const NavState x0 = true_state(sim->trajectory(), imu[k0].t_true);
    const NavState x1 = integrate(imu, k0, k0 + window, x0, imu[k0].gyro_bias, imu[k0].accel_bias, o.gravity);
    const NavState truth = true_state(sim->trajectory(), imu[k0 + window].t_true);
    double f2 = 0;  // mean |f|^2 over the window
    for (size_t k = k0; k <= k0 + window; ++k) f2 += imu[k].accel_true.squaredNorm() / static_cast<double>(window + 1);
    const ExpectedError e = expected_error(o, 1.0, std::sqrt(f2));
    const double r2 = std::pow(rotation_error(x1.q, truth.q), 2) / e.rotation2;
    const double p2 = (x1.p - truth.p).squaredNorm() / e.position2;
    sum_r += r2;
    sum_p += p2;
    worst_r = std::max(worst_r, r2);
    worst_p = std::max(worst_p, p2);
    ++windows;
  }
  ASSERT_GE(windows, 55);
  // Each normalised squared error is chi^2 with 3 degrees of freedom over 3: its mean over ~60
  // windows is 1 +- 0.11 (1 sigma); no single window beyond 8 (p = 2e-5).
  EXPECT_GT(sum_r / windows, 0.6);
  EXPECT_LT(sum_r / windows, 1.5);
  EXPECT_GT(sum_p / windows, 0.5);
  EXPECT_LT(sum_p / windows, 1.6);
  EXPECT_LT(worst_r, 8.0);
  EXPECT_LT(worst_p, 8.0);
}

TEST(SimImu, NoisySamplesOverOneSecondWindowsLandWithinWhatTheNoiseExplains) {
  expect_noisy_integration_within_noise("urban_loop");
  expect_noisy_integration_within_noise("aggressive");
}

}  // namespace
}  // namespace slict::sim
