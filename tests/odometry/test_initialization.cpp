// Initialisation from the IMU (odometry/src/initialization.hpp): a static start's still span ends where
// the body starts to move, and gravity, the gyro bias and the accelerometer bias along gravity from that span
// are as accurate as the noise densities allow (against the analytic standard deviation of a mean of white
// noise), and so are the white-noise densities it measures, which floor the configured ones.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "initialization.hpp"

namespace slict::odometry {
namespace {

using Eigen::Vector3d;

constexpr double kG = 9.81;
const Time kT0 = Time::from_sec_nsec(1700000000, 0);

/// Samples at `rate` Hz for `seconds`: the body is tilted by `tilt` (world from body), its gyro has bias
/// `bias_gyro`, and from `onset` s on it accelerates along body x by `accel(t - onset)` m/s^2. White noise
/// of the given densities (per sample: density * sqrt(rate)).
std::vector<ImuSample> imu_run(double rate, double seconds, const Eigen::Quaterniond& tilt, const Vector3d& bias_gyro,
                               double onset, const std::function<double(double)>& accel, const ImuNoise& noise,
                               uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  const double sg = noise.gyro_noise * std::sqrt(rate), sa = noise.accel_noise * std::sqrt(rate);
  const Vector3d up_body = tilt.conjugate() * Vector3d(0, 0, kG);
  std::vector<ImuSample> out;
  const auto count = static_cast<int>(seconds * rate);
  for (int i = 0; i <= count; ++i) {
    const double t = i / rate;
    ImuSample s;
    s.stamp = kT0 + Duration::seconds(t);
    s.gyro = bias_gyro + sg * Vector3d(n01(rng), n01(rng), n01(rng));
    s.accel = up_body + sa * Vector3d(n01(rng), n01(rng), n01(rng));
    if (t >= onset) s.accel.x() += accel(t - onset);
    out.push_back(s);
  }
  return out;
}

double tilt_error_rad(const Eigen::Quaterniond& estimate, const Eigen::Quaterniond& truth) {
  // Angle between the estimated and the true direction of gravity in the body frame.
  const Vector3d a = estimate.conjugate() * Vector3d::UnitZ(), b = truth.conjugate() * Vector3d::UnitZ();
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

const Eigen::Quaterniond kTilt(Eigen::AngleAxisd(0.04, Vector3d::UnitX()) * Eigen::AngleAxisd(-0.03, Vector3d::UnitY()));
const Vector3d kBiasGyro(0.002, -0.001, 0.0005);

/// A body at rest (tilted, biased gyro) for `seconds`, with the default noise.
std::vector<ImuSample> at_rest(double seconds, uint32_t seed) {
  return imu_run(200, seconds, kTilt, kBiasGyro, 1e9, [](double) { return 0.0; }, ImuNoise{}, seed);
}

/// The still span of `imu` judged in 0.1 s intervals with the default options and noise.
StillSpan span_of(const std::vector<ImuSample>& imu) {
  return still_span(imu, kT0, Duration::milliseconds(100), InitOptions{}, ImuNoise{});
}

TEST(Initialization, StillSpanEndsWhereTheBodyStartsToMove) {
  const ImuNoise noise;  // 1.7e-4 rad/s/sqrt(Hz), 2e-3 m/s^2/sqrt(Hz)
  InitOptions opt;
  const Duration interval = Duration::milliseconds(100);
  for (const double step : {0.5, 0.1, 0.05}) {
    const auto imu = imu_run(200, 4.0, kTilt, kBiasGyro, 2.0, [&](double) { return step; }, noise, 7);
    ASSERT_TRUE(is_static_start(imu, kT0, opt, kG));
    const StillSpan span = still_span(imu, kT0, interval, opt, noise);
    EXPECT_TRUE(span.moved) << step;
    // The interval holding the onset ends the span at its start: the span ends within one interval
    // before the onset, never after it.
    EXPECT_LE((span.end - kT0).seconds(), 2.0 + 1e-9) << step;
    EXPECT_GE((span.end - kT0).seconds(), 2.0 - interval.seconds() - 1e-9) << step;
  }
}

TEST(Initialization, StillSpanWithoutMotionReachesTheNewestCompleteInterval) {
  const StillSpan span = span_of(at_rest(3.05, 3));
  EXPECT_FALSE(span.moved);
  EXPECT_NEAR((span.end - kT0).seconds(), 3.0, 1e-9);
}

TEST(Initialization, StillSpanStopsAtAnImuGapAndBridgesShortHoles) {
  // No samples in (1.0, 1.8) s: more than kStillGapIntervals empty intervals, a gap that ends the span.
  auto gap = at_rest(3.0, 5);
  std::erase_if(gap, [](const ImuSample& s) {
    const double t = (s.stamp - kT0).seconds();
    return t > 1.0 + 1e-9 && t < 1.8;
  });
  const StillSpan stopped = span_of(gap);
  EXPECT_FALSE(stopped.moved);
  EXPECT_TRUE(stopped.stopped);
  EXPECT_NEAR((stopped.end - kT0).seconds(), 1.0, 1e-9);
  // A 0.25 s hole is judged with the samples after it, and the span goes on.
  auto hole = at_rest(3.0, 5);
  std::erase_if(hole, [](const ImuSample& s) {
    const double t = (s.stamp - kT0).seconds();
    return t > 1.0 + 1e-9 && t < 1.25;
  });
  const StillSpan bridged = span_of(hole);
  EXPECT_FALSE(bridged.final());
  EXPECT_NEAR((bridged.end - kT0).seconds(), 3.0, 1e-9);
}

TEST(Initialization, AJitteryTenHertzImuAtRestKeepsItsStillSpan) {
  // One sample per 0.1 s interval, stamps jittered by up to 0.5 ms and offset from the intervals: some
  // intervals hold none and the next two; the span must still reach the newest samples.
  const ImuNoise noise;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> jitter(-5e-4, 5e-4);
  auto imu = imu_run(10, 4.0, kTilt, kBiasGyro, 1e9, [](double) { return 0.0; }, noise, 21);
  for (auto& s : imu) s.stamp = s.stamp + Duration::seconds(0.0495 + jitter(rng));
  const Time t0 = imu.front().stamp;
  InitOptions opt;
  opt.duration = Duration::milliseconds(500);
  const StillSpan span = still_span(imu, t0, Duration::milliseconds(100), opt, noise);
  EXPECT_FALSE(span.final());
  EXPECT_GT((span.end - t0).seconds(), 3.7);
}

TEST(Initialization, AGentleOnsetLeavesLittleTilt) {
  // The acceleration grows as a ramp (0.2 m/s^3): the span must end before the mean it averages is
  // pulled by more than the still test's tolerance.
  const ImuNoise noise;
  InitOptions opt;
  const auto imu = imu_run(200, 4.0, kTilt, kBiasGyro, 2.0, [](double t) { return 0.2 * t; }, noise, 11);
  const StillSpan span = span_of(imu);
  ASSERT_TRUE(span.moved);
  const InitResult r = initialize_from_imu(imu, kT0, span.end, opt, kG);
  // The tolerance of one interval mean, 6 sigma = 0.038 m/s^2, is 0.22 deg of tilt; the ramp's share in
  // a 2 s mean is a fraction of it.
  EXPECT_LT(tilt_error_rad(r.state.q_world_body, kTilt), 0.05 * M_PI / 180.0);
}

TEST(Initialization, GravityAndGyroBiasFromTheStillSpanAreAsGoodAsTheNoiseAllows) {
  const ImuNoise noise;
  InitOptions opt;
  // Over many seeds the errors of a T-second average follow sigma / sqrt(T): check the rms against the
  // analytic value for the 0.3 s window and the 1.9 s still span.
  for (const double span_s : {0.3, 1.9}) {
    double tilt2 = 0, bias2 = 0;
    const int runs = 40;
    for (int k = 0; k < runs; ++k) {
      const auto imu = at_rest(2.0, static_cast<uint32_t>(100 + k));
      const InitResult r = initialize_from_imu(imu, kT0, kT0 + Duration::seconds(span_s), opt, kG);
      ASSERT_TRUE(r.is_static);
      EXPECT_EQ(r.samples, static_cast<size_t>(span_s * 200) + 1);
      tilt2 += std::pow(tilt_error_rad(r.state.q_world_body, kTilt), 2);
      bias2 += (r.state.bias_gyro - kBiasGyro).squaredNorm();
    }
    const double T = span_s + 1.0 / 200;
    // Tilt: two horizontal components of the mean specific force, each sigma_a / sqrt(T), over g.
    const double tilt_rms = noise.accel_noise / std::sqrt(T) * std::sqrt(2.0) / kG;
    const double bias_rms = noise.gyro_noise / std::sqrt(T) * std::sqrt(3.0);
    EXPECT_NEAR(std::sqrt(tilt2 / runs), tilt_rms, 0.3 * tilt_rms) << span_s;
    EXPECT_NEAR(std::sqrt(bias2 / runs), bias_rms, 0.3 * bias_rms) << span_s;
  }
}

TEST(Initialization, AStaticStartMeasuresTheAccelerometerBiasAlongGravity) {
  // At rest the specific force is R^T g + b_a: its norm minus g gives b_a along gravity; across gravity
  // b_a is one with a tilt and stays zero (the tilt takes it). Over many seeds the error along gravity
  // follows sigma_a / sqrt(T), one component of the mean.
  const ImuNoise noise;
  const InitOptions opt;
  const Vector3d bias_accel(0.03, -0.02, 0.04);  // body frame
  const double span_s = 1.9;
  double along2 = 0;
  const int runs = 40;
  for (int k = 0; k < runs; ++k) {
    auto imu = at_rest(2.0, static_cast<uint32_t>(300 + k));
    for (auto& m : imu) m.accel += bias_accel;
    const InitResult r = initialize_from_imu(imu, kT0, kT0 + Duration::seconds(span_s), opt, kG);
    ASSERT_TRUE(r.is_static);
    const Vector3d up_body = r.state.q_world_body.conjugate() * Vector3d::UnitZ();
    // The estimate lies along the measured gravity, and the specific force less it is g exactly.
    EXPECT_LT(r.state.bias_accel.cross(up_body).norm(), 1e-12);
    EXPECT_NEAR((r.mean_accel - r.state.bias_accel).norm(), kG, 1e-9);
    const Vector3d true_up = kTilt.conjugate() * Vector3d::UnitZ();
    along2 += std::pow(r.state.bias_accel.dot(up_body) - bias_accel.dot(true_up), 2);
  }
  const double T = span_s + 1.0 / 200;
  const double along_rms = noise.accel_noise / std::sqrt(T);
  EXPECT_NEAR(std::sqrt(along2 / runs), along_rms, 0.3 * along_rms);
  // Without the estimate the error would be the bias along gravity itself, about 28 sigma here.
  EXPECT_GT(std::abs(bias_accel.dot(kTilt.conjugate() * Vector3d::UnitZ())), 20 * along_rms);
}

TEST(Initialization, AStaticStartMeasuresTheWhiteNoiseDensities) {
  // At rest the samples are a constant plus white noise: their spread gives the densities. Over many seeds
  // the relative error of the estimate follows 1 / sqrt(6 (n - 1)) (the standard error of a standard
  // deviation from n samples, averaged over three axes), 2.2 % for the 1.9 s span at 200 Hz.
  const InitOptions opt;
  const double span_s = 1.9;
  for (const double scale : {0.5, 1.0, 2.0}) {  // the default densities, half and twice them
    ImuNoise noise;
    noise.gyro_noise *= scale;
    noise.accel_noise *= scale;
    double gyro2 = 0, accel2 = 0;
    const int runs = 40;
    size_t n = 0;
    for (int k = 0; k < runs; ++k) {
      const auto imu = imu_run(200, 2.0, kTilt, kBiasGyro, 1e9, [](double) { return 0.0; }, noise,
                               static_cast<uint32_t>(500 + k));
      const InitResult r = initialize_from_imu(imu, kT0, kT0 + Duration::seconds(span_s), opt, kG);
      ASSERT_TRUE(r.is_static);
      n = r.samples;
      gyro2 += std::pow(r.gyro_noise_at_rest / noise.gyro_noise - 1, 2);
      accel2 += std::pow(r.accel_noise_at_rest / noise.accel_noise - 1, 2);
    }
    const double rel_rms = 1.0 / std::sqrt(6.0 * static_cast<double>(n - 1));
    EXPECT_NEAR(std::sqrt(gyro2 / runs), rel_rms, 0.3 * rel_rms) << scale;
    EXPECT_NEAR(std::sqrt(accel2 / runs), rel_rms, 0.3 * rel_rms) << scale;
  }
  // Noise-free samples measure 0; too few samples, or a moving start, measure nothing.
  ImuNoise none;
  none.gyro_noise = none.accel_noise = 0;
  const auto quiet = imu_run(200, 2.0, kTilt, kBiasGyro, 1e9, [](double) { return 0.0; }, none, 1);
  const InitResult q = initialize_from_imu(quiet, kT0, kT0 + Duration::seconds(1.0), opt, kG);
  EXPECT_LT(q.gyro_noise_at_rest, 1e-12);
  EXPECT_LT(q.accel_noise_at_rest, 1e-12);
  std::vector<Vector3d> few(kMinNoiseSamples - 1, Vector3d::Ones());
  few[0] = Vector3d::Zero();
  EXPECT_EQ(noise_density_at_rest(few, 1.0), 0.0);
  auto moving = imu_run(200, 1.0, kTilt, kBiasGyro, 0.0, [](double t) { return std::sin(4 * M_PI * t); }, ImuNoise{}, 2);
  const InitResult m = initialize_from_imu(moving, kT0, kT0 + opt.duration, opt, kG);
  ASSERT_FALSE(m.is_static);
  EXPECT_EQ(m.gyro_noise_at_rest, 0.0);
  EXPECT_EQ(m.accel_noise_at_rest, 0.0);
}

TEST(Initialization, AConfiguredNoiseTheImuAtRestContradictsIsRaisedToTheMeasuredOne) {
  ImuNoise configured;
  configured.gyro_noise = 1e-4;
  configured.accel_noise = 2e-3;
  configured.gyro_bias_random_walk = 3e-6;
  configured.accel_bias_random_walk = 4e-5;
  // The gyro measured at 3x its configured density is raised; the accelerometer at 1.2x is kept (within the
  // ratio 1.5), and a measurement below the configured value never lowers it.
  const ImuNoise a = with_noise_floor(configured, {3e-4, 2.4e-3}, 1.5);
  EXPECT_EQ(a.gyro_noise, 3e-4);
  EXPECT_EQ(a.accel_noise, 2e-3);
  EXPECT_EQ(a.gyro_bias_random_walk, 3e-6);  // the random walks are not measurable at rest
  EXPECT_EQ(a.accel_bias_random_walk, 4e-5);
  const ImuNoise b = with_noise_floor(configured, {0.5e-4, 0.1e-3}, 1.5);
  EXPECT_EQ(b.gyro_noise, 1e-4);
  EXPECT_EQ(b.accel_noise, 2e-3);
  const ImuNoise off = with_noise_floor(configured, {3e-4, 9e-3}, 0.0);
  EXPECT_EQ(off.gyro_noise, 1e-4);
  EXPECT_EQ(off.accel_noise, 2e-3);
  // The still span is judged with the floored densities: with a configured noise a third of the truth, the
  // unfloored tolerances are 2 true sigmas and end the span of a body at rest early.
  ImuNoise third;
  third.gyro_noise /= 3;
  third.accel_noise /= 3;
  const auto imu = at_rest(5.0, 21);
  const InitOptions opt;
  const StillSpan unfloored = still_span(imu, kT0, Duration::milliseconds(100), opt, third);
  const ImuNoise floored = with_noise_floor(third, noise_at_rest(imu, kT0, kT0 + opt.duration), opt.noise_floor_ratio);
  EXPECT_NEAR(floored.gyro_noise, ImuNoise{}.gyro_noise, 0.2 * ImuNoise{}.gyro_noise);
  EXPECT_NEAR(floored.accel_noise, ImuNoise{}.accel_noise, 0.2 * ImuNoise{}.accel_noise);
  const StillSpan span = still_span(imu, kT0, Duration::milliseconds(100), opt, floored);
  EXPECT_TRUE(unfloored.moved);
  EXPECT_LT((unfloored.end - kT0).seconds(), 2.0);
  EXPECT_FALSE(span.moved);
  EXPECT_GT((span.end - kT0).seconds(), 4.5);
}

TEST(Initialization, AMovingStartIsNotStatic) {
  const ImuNoise noise;
  InitOptions opt;
  // Walking: the specific force swings by 1 m/s^2 at 2 Hz.
  auto imu = imu_run(200, 1.0, kTilt, kBiasGyro, 0.0, [](double t) { return std::sin(4 * M_PI * t); }, noise, 2);
  EXPECT_FALSE(is_static_start(imu, kT0, opt, kG));
  for (auto& s : imu) {  // no swing, turning at 0.3 rad/s
    s.accel.x() -= std::sin(4 * M_PI * (s.stamp - kT0).seconds());
    s.gyro.z() += 0.3;
  }
  EXPECT_FALSE(is_static_start(imu, kT0, opt, kG));
  const InitResult r = initialize_from_imu(imu, kT0, kT0 + opt.duration, opt, kG);
  EXPECT_FALSE(r.is_static);
  EXPECT_EQ(r.state.bias_gyro, Vector3d::Zero());
  EXPECT_EQ(r.state.bias_accel, Vector3d::Zero());
}

TEST(Initialization, StillSpanOptionsAreChecked) {
  InitOptions opt;
  EXPECT_TRUE(opt.validate().ok());
  opt.max_still_duration = Duration::milliseconds(100);  // shorter than duration (0.3 s)
  const Status s = opt.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("max_still_duration"), std::string::npos);
  opt.max_still_duration = Duration::seconds(0.0);  // off
  EXPECT_TRUE(opt.validate().ok());
  opt.noise_floor_ratio = 0.5;  // would replace densities above the measured ones
  const Status r = opt.validate();
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("noise_floor_ratio"), std::string::npos);
  opt.noise_floor_ratio = 0.0;  // off
  EXPECT_TRUE(opt.validate().ok());
}

}  // namespace
}  // namespace slict::odometry
