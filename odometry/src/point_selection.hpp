#pragma once
// Which points of a scan become point-to-surfel factors: a body-frame voxel grid keeps the point nearest
// each voxel's centre (spreading factors over the scene, as the reference code's ~0.8 m spacing), then a
// uniform stride caps the count.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/types.hpp"
#include "slict/odometry/estimator_options.hpp"

namespace slict::odometry {

struct FactorPoint {
  Eigen::Vector3d f_body;   // raw (not deskewed) point in the body frame at its own time
  Time t;
  double range = 0;         // |f_body|, for the association score
  uint64_t state = 0;       // absolute id of the state before t (the factor ties state and state + 1)
  double s = 0;             // (t - t_state) / (t_state+1 - t_state), eq. (7)
};

/// `state_times` are the times of states first_state, first_state + 1, ... covering the scan.
std::vector<FactorPoint> select_factor_points(const PointCloud& cloud_body, const std::vector<Time>& state_times,
                                              uint64_t first_state, const EstimatorOptions& options);

}  // namespace slict::odometry
