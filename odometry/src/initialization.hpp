#pragma once
// Initialisation of the first state from the IMU alone (static or moving start).
#include <vector>

#include "slict/interfaces/types.hpp"
#include "slict/odometry/estimator_options.hpp"
#include "slict/odometry/preintegration.hpp"
#include "slict/odometry/state.hpp"

namespace slict::odometry {

struct InitResult {
  NavState state;        // at t0: roll and pitch from gravity, yaw 0, p = 0, v = 0
  bool is_static = false;
  Time span_end;         // the last instant whose samples were averaged
  size_t samples = 0;    // samples averaged
  Eigen::Vector3d mean_gyro = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_accel = Eigen::Vector3d::Zero();
  // A static start's white-noise densities, measured from the spread of the samples about their mean
  // (noise_density_at_rest): rad/s/sqrt(Hz) and m/s^2/sqrt(Hz); 0 when not measured (a moving start, or
  // fewer than kMinNoiseSamples samples).
  double gyro_noise_at_rest = 0;
  double accel_noise_at_rest = 0;
};

/// Samples a static start needs before its noise densities are measured.
constexpr size_t kMinNoiseSamples = 10;

/// The white-noise density of samples of a constant signal: the sample variance about the mean, averaged
/// over the three axes, times the mean sample interval dt, square-rooted (a density sigma gives samples of
/// standard deviation sigma / sqrt(dt)). Its relative standard error is about 1 / sqrt(6 (n - 1)).
/// 0 for fewer than kMinNoiseSamples samples or a span of zero length.
double noise_density_at_rest(const std::vector<Eigen::Vector3d>& samples, double span_seconds);

/// The gyro's and the accelerometer's noise_density_at_rest over the samples in [t0, t1] (0 where not
/// measurable), for a span the caller knows to be still.
struct NoiseAtRest {
  double gyro = 0;   // rad/s/sqrt(Hz)
  double accel = 0;  // m/s^2/sqrt(Hz)
};
NoiseAtRest noise_at_rest(const std::vector<ImuSample>& imu, Time t0, Time t1);

/// The configured noise with each white-noise density that lies below the measured one by more than
/// `ratio` replaced by the measured one (InitOptions::noise_floor_ratio; 0: unchanged). Never lowers one.
ImuNoise with_noise_floor(const ImuNoise& configured, const NoiseAtRest& at_rest, double ratio);

/// Whether the samples in [t0, t0 + options.duration] are a static start: small mean and spread of the
/// rate, |mean specific force| close to g, small spread of the specific force.
bool is_static_start(const std::vector<ImuSample>& imu, Time t0, const InitOptions& options, double gravity);

/// Where a static start's still span ends, judged in consecutive intervals of `interval` from
/// t0 + options.duration on: an interval whose mean rate or mean specific force differs from the mean of
/// the span so far by more than options.still_sigmas standard deviations of an interval mean (from the
/// noise densities: sigma / sqrt(interval length)), or whose samples spread beyond static_gyro_max /
/// static_accel_max about their mean, ends it at its own start (`moved`). An interval without a sample
/// (an IMU as slow as the intervals, or jittery) is judged together with the next ones; kStillGapIntervals
/// empty intervals in a row are an IMU gap, which ends the span there (`stopped`). Otherwise the span
/// reaches the last complete interval before the newest sample and may still grow.
constexpr int kStillGapIntervals = 5;
struct StillSpan {
  Time end;
  bool moved = false;    // the body moved: the span is final
  bool stopped = false;  // an IMU gap: the span is final
  bool final() const { return moved || stopped; }
};
StillSpan still_span(const std::vector<ImuSample>& imu, Time t0, Duration interval, const InitOptions& options,
                     const ImuNoise& noise);

/// Averages the samples in [t0, t1]. A static start (is_static_start over the first options.duration)
/// also gives the gyro bias (the mean rate) and the accelerometer bias along gravity (the mean specific
/// force's norm minus `gravity`; across gravity the bias cannot be told from a tilt and stays zero). A
/// moving start takes gravity from the mean specific force (good while accelerations average out) and zero
/// biases. A static start measures the white-noise densities too (InitResult::*_noise_at_rest).
InitResult initialize_from_imu(const std::vector<ImuSample>& imu, Time t0, Time t1, const InitOptions& options,
                               double gravity);

}  // namespace slict::odometry
