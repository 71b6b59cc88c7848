#include "slict/loop/cloud_ops.hpp"

#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace slict::loop {
namespace {

/// A voxel's integer coordinates packed in 64 bits (21 bits each, +-1e6 voxels per axis).
uint64_t voxel_key(const Eigen::Vector3d& p, double inv_size) {
  constexpr int64_t kOffset = int64_t{1} << 20;
  constexpr uint64_t kMask = (uint64_t{1} << 21) - 1;
  uint64_t key = 0;
  for (int i = 0; i < 3; ++i) {
    const auto c = static_cast<int64_t>(std::floor(p[i] * inv_size)) + kOffset;
    key = (key << 21) | (static_cast<uint64_t>(c) & kMask);
  }
  return key;
}

}  // namespace

Points to_points(const PointCloud& cloud) {
  Points out;
  out.reserve(cloud.size());
  for (const Point& p : cloud.points) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out.push_back(p.xyz_d());
  }
  return out;
}

Points transform_points(const Points& points_b, const Pose& T_a_b) {
  const Eigen::Matrix3d R = T_a_b.R();
  Points out;
  out.reserve(points_b.size());
  for (const Eigen::Vector3d& p : points_b) out.push_back(R * p + T_a_b.p);
  return out;
}

Points voxel_downsample(const Points& points, double voxel_size) {
  if (!(voxel_size > 0)) return points;
  const double inv = 1.0 / voxel_size;
  struct Cell {
    Eigen::Vector3d sum;
    int count;
  };
  std::unordered_map<uint64_t, size_t> index;
  std::vector<Cell> cells;
  index.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    const auto [it, inserted] = index.try_emplace(voxel_key(p, inv), cells.size());
    if (inserted) {
      cells.push_back({p, 1});
    } else {
      cells[it->second].sum += p;
      ++cells[it->second].count;
    }
  }
  Points out;
  out.reserve(cells.size());
  for (const Cell& c : cells) out.push_back(c.sum / static_cast<double>(c.count));
  return out;
}

}  // namespace slict::loop
