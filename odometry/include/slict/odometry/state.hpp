#pragma once
// The estimator's state at one instant (METHOD.md eq. 1): X = (R, p, v, b_g, b_a), body = IMU frame,
// world frame z up with gravity g_world = (0, 0, -g).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/time.hpp"

namespace slict::odometry {

struct NavState {
  Time stamp;
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_world_body = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_gyro = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_accel = Eigen::Vector3d::Zero();

  Pose T_world_body() const { return Pose(q_world_body, p_world_body); }
};

}  // namespace slict::odometry
