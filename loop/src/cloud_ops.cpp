#include "slict/loop/cloud_ops.hpp"

#include <cmath>
#include <cstdint>

#include <tsl/robin_map.h>

#include "slict/interfaces/voxel_hash.hpp"

namespace slict::loop {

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
  tsl::robin_map<uint64_t, size_t, VoxelKeyHash> index;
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
