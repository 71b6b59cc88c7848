#pragma once
// Voxel addressing of the octree: depth d has edge 2^d leaf_size; voxel (x, y, z) at depth d spans
// [x 2^d l, (x + 1) 2^d l) and likewise in y and z, in the map's (world) frame.
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

namespace slict::mapping {

struct VoxelKey {
  int depth = 0;
  int64_t x = 0, y = 0, z = 0;

  bool operator==(const VoxelKey&) const = default;
  VoxelKey parent() const { return {depth + 1, x >> 1, y >> 1, z >> 1}; }  // >> floors negative keys
};

/// floor(x) as an integer for |x| < 2^62, exact (a truncating conversion and one compare: much cheaper
/// than std::floor on baseline x86-64, which has no rounding instruction).
inline int64_t floor_to_int(double x) {
  const auto i = static_cast<int64_t>(x);
  return x < static_cast<double>(i) ? i - 1 : i;
}

/// Edge of a voxel at `depth` (0..62), m: leaf_size times a power of two, exact (the same value as
/// std::ldexp(leaf_size, depth), without the library call).
inline double voxel_edge(double leaf_size, int depth) {
  return leaf_size * static_cast<double>(int64_t{1} << depth);
}

/// Lower corner of the voxel, m.
inline Eigen::Vector3d voxel_lower(const VoxelKey& k, double leaf_size) {
  const double e = voxel_edge(leaf_size, k.depth);
  return {static_cast<double>(k.x) * e, static_cast<double>(k.y) * e, static_cast<double>(k.z) * e};
}

/// Upper corner of the voxel, m.
inline Eigen::Vector3d voxel_upper(const VoxelKey& k, double leaf_size) {
  const double e = voxel_edge(leaf_size, k.depth);
  return {static_cast<double>(k.x + 1) * e, static_cast<double>(k.y + 1) * e, static_cast<double>(k.z + 1) * e};
}

/// Centre of the voxel (the anchor of its moments), m.
inline Eigen::Vector3d voxel_centre(const VoxelKey& k, double leaf_size) {
  const double e = voxel_edge(leaf_size, k.depth);
  return {(static_cast<double>(k.x) + 0.5) * e, (static_cast<double>(k.y) + 0.5) * e,
          (static_cast<double>(k.z) + 0.5) * e};
}

}  // namespace slict::mapping
