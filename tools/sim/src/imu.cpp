#include "slict/sim/imu.hpp"

#include <cmath>

#include "slict/sim/random.hpp"

namespace slict::sim {
namespace {

Eigen::Vector3d gaussian3(uint64_t seed, Stream stream, uint64_t k) {
  return {gaussian(seed, stream, 3 * k), gaussian(seed, stream, 3 * k + 1), gaussian(seed, stream, 3 * k + 2)};
}

}  // namespace

void SimImuOptions::describe(FieldVisitor& v) {
  v.field("topic", topic, "sensor_msgs/Imu topic");
  v.field("frame_id", frame_id, "header.frame_id (the body frame is the IMU frame)");
  v.field("rate_hz", rate_hz, Range::closed(10.0, 2000.0), "samples per second");
  v.field("time_offset", time_offset, Range::closed(-1.0, 1.0), "s; the IMU clock reads true time - time_offset");
  v.field("gyro_noise", gyro_noise, Range::non_negative(), "gyro white noise density, rad/s/sqrt(Hz)");
  v.field("accel_noise", accel_noise, Range::non_negative(), "accelerometer white noise density, m/s^2/sqrt(Hz)");
  v.field("gyro_bias_random_walk", gyro_bias_random_walk, Range::non_negative(), "rad/s^2/sqrt(Hz)");
  v.field("accel_bias_random_walk", accel_bias_random_walk, Range::non_negative(), "m/s^3/sqrt(Hz)");
  v.field("initial_gyro_bias", initial_gyro_bias, Range::non_negative(), "rad/s, sigma of the turn-on bias per axis");
  v.field("initial_accel_bias", initial_accel_bias, Range::non_negative(), "m/s^2, sigma of the turn-on bias");
  v.field("gravity", gravity, Range::closed(9.0, 10.5), "m/s^2 along -z of the world");
}

ImuOptions SimImuOptions::calibration() const {
  ImuOptions c;
  c.topic = topic;
  c.time_offset = time_offset;
  c.rate_hz = rate_hz;
  c.gravity = gravity;
  // The calibration keeps strictly positive densities (a noise-free run still needs weights).
  auto positive = [](double x, double fallback) { return x > 0.0 ? x : fallback; };
  c.gyro_noise = positive(gyro_noise, ImuOptions{}.gyro_noise);
  c.accel_noise = positive(accel_noise, ImuOptions{}.accel_noise);
  c.gyro_bias_random_walk = positive(gyro_bias_random_walk, ImuOptions{}.gyro_bias_random_walk);
  c.accel_bias_random_walk = positive(accel_bias_random_walk, ImuOptions{}.accel_bias_random_walk);
  return c;
}

Eigen::Vector3d specific_force(const KinematicState& state, double gravity) {
  const Eigen::Vector3d g_world(0.0, 0.0, -gravity);
  return state.T_world_body.q.conjugate() * (state.a_world - g_world);
}

std::vector<ImuRecord> simulate_imu(const Trajectory& trajectory, const SimImuOptions& o, Time first, size_t count,
                                    uint64_t seed) {
  const double dt = 1.0 / o.rate_hz;
  const double sqrt_rate = std::sqrt(o.rate_hz);
  const double sqrt_dt = std::sqrt(dt);
  Eigen::Vector3d bg = o.initial_gyro_bias * gaussian3(seed, Stream::kImuInitialBias, 0);
  Eigen::Vector3d ba = o.initial_accel_bias * gaussian3(seed, Stream::kImuInitialBias, 1);
  std::vector<ImuRecord> out(count);
  for (size_t k = 0; k < count; ++k) {
    ImuRecord& r = out[k];
    r.t_true = first + Duration::seconds(static_cast<double>(k) * dt);
    const KinematicState x = trajectory.evaluate(r.t_true);
    r.gyro_true = x.omega_body;
    r.accel_true = specific_force(x, o.gravity);
    r.gyro_bias = bg;
    r.accel_bias = ba;
    r.measured.stamp = r.t_true - o.time_offset;
    r.measured.gyro = r.gyro_true + bg + o.gyro_noise * sqrt_rate * gaussian3(seed, Stream::kImuGyroNoise, k);
    r.measured.accel = r.accel_true + ba + o.accel_noise * sqrt_rate * gaussian3(seed, Stream::kImuAccelNoise, k);
    // Bias random walk to the next sample: b_{k+1} = b_k + sigma_c sqrt(dt) w_k.
    bg += o.gyro_bias_random_walk * sqrt_dt * gaussian3(seed, Stream::kImuGyroBias, k);
    ba += o.accel_bias_random_walk * sqrt_dt * gaussian3(seed, Stream::kImuAccelBias, k);
  }
  return out;
}

}  // namespace slict::sim
