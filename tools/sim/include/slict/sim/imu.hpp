#pragma once
// The IMU of the body: angular rate and specific force in the body (IMU) frame from the true
// trajectory, gravity g along -z of the world, white noise and bias random walks discretised at the
// sample rate: sigma_d = sigma_c sqrt(rate) for white noise, sigma_c / sqrt(rate) per step for the
// bias walks.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/options.hpp"
#include "slict/interfaces/sensors.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/sim/trajectory.hpp"

namespace slict::sim {

struct SimImuOptions final : Options {
  std::string topic = "/imu/data";
  std::string frame_id = "imu";
  double rate_hz = 200.0;
  Duration time_offset;              // the IMU clock reads true time - time_offset
  // Continuous-time densities, the VN100-like defaults of ImuOptions (interfaces/sensors.hpp).
  double gyro_noise = ImuOptions{}.gyro_noise;                          // rad/s/sqrt(Hz)
  double accel_noise = ImuOptions{}.accel_noise;                        // m/s^2/sqrt(Hz)
  double gyro_bias_random_walk = ImuOptions{}.gyro_bias_random_walk;    // rad/s^2/sqrt(Hz)
  double accel_bias_random_walk = ImuOptions{}.accel_bias_random_walk;  // m/s^3/sqrt(Hz)
  double initial_gyro_bias = 1e-3;   // rad/s, standard deviation of the turn-on bias per axis
  double initial_accel_bias = 2e-2;  // m/s^2
  double gravity = ImuOptions{}.gravity;

  void describe(FieldVisitor& v) override;
  /// The IMU part of the calibration file (sensors.hpp), with this IMU's noise.
  ImuOptions calibration() const;
};

/// One IMU sample with the truth behind it.
struct ImuRecord {
  Time t_true;                  // body clock
  ImuSample measured;           // stamp in the IMU clock (t_true - time_offset), noisy values
  Eigen::Vector3d gyro_true = Eigen::Vector3d::Zero();   // omega_body
  Eigen::Vector3d accel_true = Eigen::Vector3d::Zero();  // R^T (a - g_world)
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
};

/// Specific force in the body frame: f = R_world_body^T (a_world - g_world), g_world = (0, 0, -g).
Eigen::Vector3d specific_force(const KinematicState& state, double gravity);

/// Samples k = 0 .. count-1 at t_true = first + k / rate_hz, deterministic for the seed.
std::vector<ImuRecord> simulate_imu(const Trajectory& trajectory, const SimImuOptions& options, Time first,
                                    size_t count, uint64_t seed);

}  // namespace slict::sim
