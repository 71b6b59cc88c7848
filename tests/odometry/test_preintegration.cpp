// Preintegration against an analytic trajectory, its bias Jacobians against re-integration with a
// perturbed bias, and its covariance against Monte-Carlo noise.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Eigenvalues>

#include "analytic_motion.hpp"
#include "slict/interfaces/lie.hpp"
#include "slict/odometry/preintegration.hpp"

namespace slict::odometry {
namespace {

using test::AnalyticMotion;

Time at(double t) { return Time::from_ns(static_cast<int64_t>(std::llround(t * 1e9))); }

TEST(Preintegration, PredictsTheAnalyticTrajectory) {
  const AnalyticMotion m;
  for (double rate : {100.0, 400.0, 2000.0}) {
    Preintegration pre(at(1.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), ImuNoise{});
    ASSERT_TRUE(pre.integrate(m.imu(0.9, 1.6, rate), at(1.5)));
    const NavState x1 = pre.predict(m.state(1.0), m.gravity);
    const NavState truth = m.state(1.5);
    const double ep = (x1.p_world_body - truth.p_world_body).norm();
    const double er = lie::log_quat(x1.q_world_body.conjugate() * truth.q_world_body).norm();
    // Midpoint integration over 0.5 s: second-order in the step.
    const double h = 1.0 / rate;
    EXPECT_LT(ep, 2.0 * h * h + 1e-7) << "rate " << rate;
    EXPECT_LT(er, 2.0 * h * h + 1e-7) << "rate " << rate;
    EXPECT_NEAR(pre.residual(m.state(1.0), truth, m.gravity).norm(), 0.0, 4.0 * h * h + 1e-7);
  }
}

TEST(Preintegration, RejectsSamplesThatDoNotCoverTheInterval) {
  const AnalyticMotion m;
  Preintegration pre(at(1.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), ImuNoise{});
  EXPECT_FALSE(pre.integrate(m.imu(1.05, 1.6, 200), at(1.5)));
  EXPECT_FALSE(pre.integrate(m.imu(0.9, 1.4, 200), at(1.5)));
  EXPECT_FALSE(pre.integrate({}, at(1.5)));
}

TEST(Preintegration, BiasJacobiansMatchReintegration) {
  const AnalyticMotion m;
  const auto imu = m.imu(0.0, 0.6, 200);
  const Eigen::Vector3d bg0(0.01, -0.02, 0.005), ba0(0.1, 0.05, -0.08);
  Preintegration base(at(0.0), bg0, ba0, ImuNoise{});
  ASSERT_TRUE(base.integrate(imu, at(0.5)));
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    for (bool gyro : {true, false}) {
      Eigen::Vector3d dbg = Eigen::Vector3d::Zero(), dba = Eigen::Vector3d::Zero();
      (gyro ? dbg : dba)[k] = h;
      Preintegration plus = base, minus = base;
      plus.repropagate(bg0 + dbg, ba0 + dba);
      minus.repropagate(bg0 - dbg, ba0 - dba);
      const Eigen::Vector3d num_R = lie::log_so3(minus.delta_R().transpose() * plus.delta_R()) / (2 * h);
      const Eigen::Vector3d num_v = (plus.delta_v() - minus.delta_v()) / (2 * h);
      const Eigen::Vector3d num_p = (plus.delta_p() - minus.delta_p()) / (2 * h);
      if (gyro) {
        EXPECT_NEAR((num_R - base.dR_dbg().col(k)).norm(), 0.0, 2e-4 * base.dR_dbg().norm());
        EXPECT_NEAR((num_v - base.dv_dbg().col(k)).norm(), 0.0, 2e-4 * base.dv_dbg().norm());
        EXPECT_NEAR((num_p - base.dp_dbg().col(k)).norm(), 0.0, 2e-4 * base.dp_dbg().norm());
      } else {
        EXPECT_NEAR(num_R.norm(), 0.0, 1e-8);
        EXPECT_NEAR((num_v - base.dv_dba().col(k)).norm(), 0.0, 1e-6 * base.dv_dba().norm());
        EXPECT_NEAR((num_p - base.dp_dba().col(k)).norm(), 0.0, 1e-6 * base.dp_dba().norm());
      }
    }
  }
}

TEST(Preintegration, FirstOrderBiasCorrectionIsCloseToReintegration) {
  const AnalyticMotion m;
  const Eigen::Vector3d bg_true(0.02, -0.01, 0.015), ba_true(0.2, -0.1, 0.15);
  const auto imu = m.imu(0.0, 0.6, 400, bg_true, ba_true);
  Preintegration pre(at(0.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), ImuNoise{});
  ASSERT_TRUE(pre.integrate(imu, at(0.5)));
  NavState x0 = m.state(0.0);
  x0.bias_gyro = bg_true;
  x0.bias_accel = ba_true;
  const NavState x1 = pre.predict(x0, m.gravity);
  const NavState truth = m.state(0.5);
  EXPECT_LT((x1.p_world_body - truth.p_world_body).norm(), 2e-4);
  EXPECT_LT(lie::log_quat(x1.q_world_body.conjugate() * truth.q_world_body).norm(), 2e-4);
  EXPECT_LT((x1.v_world - truth.v_world).norm(), 1e-3);
}

TEST(Preintegration, CovarianceMatchesMonteCarlo) {
  const AnalyticMotion m;
  ImuNoise noise;
  noise.gyro_noise = 1e-2;
  noise.accel_noise = 5e-2;
  const double rate = 200;
  const auto clean = m.imu(0.0, 1.0, rate);
  Preintegration ref(at(0.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), noise);
  ASSERT_TRUE(ref.integrate(clean, at(1.0)));
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  const int trials = 1000;
  Eigen::Matrix<double, 9, 9> sample = Eigen::Matrix<double, 9, 9>::Zero();
  // The model's noise is white per integration interval (variance sigma^2 / dt). The integrator averages
  // an interval's two end samples, so each interval gets its own pair of samples carrying the same noise
  // (the second 1 ns before the next interval starts).
  for (int t = 0; t < trials; ++t) {
    std::vector<ImuSample> noisy;
    for (size_t k = 0; k + 1 < clean.size(); ++k) {
      const double dt = (clean[k + 1].stamp - clean[k].stamp).seconds();
      const Eigen::Vector3d ng(n01(rng), n01(rng), n01(rng)), na(n01(rng), n01(rng), n01(rng));
      ImuSample a = clean[k], b = clean[k + 1];
      a.gyro += ng * noise.gyro_noise / std::sqrt(dt);
      b.gyro += ng * noise.gyro_noise / std::sqrt(dt);
      a.accel += na * noise.accel_noise / std::sqrt(dt);
      b.accel += na * noise.accel_noise / std::sqrt(dt);
      b.stamp = b.stamp - Duration::nanoseconds(1);
      noisy.push_back(a);
      noisy.push_back(b);
    }
    noisy.push_back(clean.back());
    Preintegration p(at(0.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), noise);
    ASSERT_TRUE(p.integrate(noisy, at(1.0)));
    Eigen::Matrix<double, 9, 1> e;
    e.segment<3>(0) = lie::log_so3(ref.delta_R().transpose() * p.delta_R());
    e.segment<3>(3) = p.delta_v() - ref.delta_v();
    e.segment<3>(6) = p.delta_p() - ref.delta_p();
    sample += e * e.transpose() / trials;
  }
  const Eigen::Matrix<double, 9, 9> model = ref.covariance().topLeftCorner<9, 9>();
  for (int i = 0; i < 9; ++i) {
    // 1000 trials: the sample variance is within ~10 % of the truth; allow 20 %.
    EXPECT_NEAR(sample(i, i) / model(i, i), 1.0, 0.2) << "diagonal " << i;
  }
}

TEST(Preintegration, SingleStepCovarianceIsTheIntegratedWhiteNoise) {
  // One IMU sample per state interval (a 10 Hz IMU): one integration step. White accelerometer noise of
  // density s integrated over dt gives Cov[v] = s^2 dt, Cov[p, v] = s^2 dt^2 / 2, Cov[p] = s^2 dt^3 / 3 (per
  // axis, with no rotation: the gyro is zero), a positive definite block; its information stays finite.
  ImuNoise noise;
  noise.accel_noise = 2e-3;
  noise.gyro_noise = 1.7e-4;
  const double dt = 0.05;
  std::vector<ImuSample> samples(2);
  samples[0].stamp = at(0.0);
  samples[1].stamp = at(dt);
  for (auto& s : samples) s.accel = Eigen::Vector3d(0.3, -0.1, 9.81);
  Preintegration p(at(0.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), noise);
  ASSERT_TRUE(p.integrate(samples, at(dt)));
  const auto& C = p.covariance();
  const double s2 = noise.accel_noise * noise.accel_noise;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(C(kResV + i, kResV + i) / (s2 * dt), 1.0, 1e-9);
    EXPECT_NEAR(C(kResP + i, kResV + i) / (s2 * dt * dt / 2), 1.0, 1e-9);
    EXPECT_NEAR(C(kResP + i, kResP + i) / (s2 * dt * dt * dt / 3), 1.0, 1e-9);
  }
  Eigen::Matrix<double, 6, 6> pv;
  pv << C.block<3, 3>(kResV, kResV), C.block<3, 3>(kResV, kResP),
      C.block<3, 3>(kResP, kResV), C.block<3, 3>(kResP, kResP);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(pv);
  // The smallest eigenvalue of [[dt, dt^2/2], [dt^2/2, dt^3/3]] s^2 (the exact 2x2 solution).
  const double a = dt, b = dt * dt / 2, c = dt * dt * dt / 3;
  const double lmin = s2 * ((a + c) / 2 - std::sqrt((a - c) * (a - c) / 4 + b * b));
  EXPECT_NEAR(es.eigenvalues()[0] / lmin, 1.0, 1e-6);
  const Preintegration::Mat15 L = p.sqrt_information();
  EXPECT_TRUE(L.allFinite());
  // The information along p - v dt / 2 is 1 / (s^2 dt^3 / 12), not the 1e12 of a singular covariance.
  EXPECT_LT((L.transpose() * L)(kResP, kResP), 2.0 / (s2 * dt * dt * dt / 12));
}

}  // namespace
}  // namespace slict::odometry
