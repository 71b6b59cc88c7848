#pragma once
// Small point-set operations the loop closer needs: conversion from PointCloud, rigid transforms and
// voxel-grid downsampling (one centroid per occupied voxel).
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/types.hpp"

namespace slict::loop {

using Points = std::vector<Eigen::Vector3d>;

/// The xyz of every finite point of `cloud` (non-finite returns are skipped).
Points to_points(const PointCloud& cloud);

/// p_a = T_a_b * p_b for every point.
Points transform_points(const Points& points_b, const Pose& T_a_b);

/// The centroid of the points in each occupied cube of edge `voxel_size` (m). Deterministic: voxels in
/// the order of their first point. voxel_size <= 0 returns the input unchanged.
Points voxel_downsample(const Points& points, double voxel_size);

}  // namespace slict::loop
