#pragma once
// Initialisation of the first state from the IMU alone (static or moving start).
#include <vector>

#include "slict/interfaces/types.hpp"
#include "slict/odometry/estimator_options.hpp"
#include "slict/odometry/state.hpp"

namespace slict::odometry {

struct InitResult {
  NavState state;        // at t0: roll and pitch from gravity, yaw 0, p = 0, v = 0
  bool is_static = false;
  Eigen::Vector3d mean_gyro = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_accel = Eigen::Vector3d::Zero();
};

/// Uses the samples in [t0, t0 + options.duration]. A static start (small mean and spread of the gyro,
/// |mean accel| close to g, small accel spread) also gives the gyro bias (the mean rate). A moving start
/// takes gravity from the mean specific force (good while accelerations average out) and zero biases.
InitResult initialize_from_imu(const std::vector<ImuSample>& imu, Time t0, const InitOptions& options, double gravity);

}  // namespace slict::odometry
