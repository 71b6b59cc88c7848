#pragma once
// Shared fixtures of the mapping tests: random and planar clouds, and brute-force moments per voxel.
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>

#include "slict/mapping/surfel_map.hpp"

namespace slict::mapping::test {

inline std::shared_ptr<PointCloud> cloud_of(const std::vector<Eigen::Vector3d>& pts) {
  auto c = std::make_shared<PointCloud>();
  for (const auto& p : pts) {
    Point q;
    q.x = static_cast<float>(p.x());
    q.y = static_cast<float>(p.y());
    q.z = static_cast<float>(p.z());
    c->points.push_back(q);
  }
  return c;
}

inline std::vector<Eigen::Vector3d> random_points(std::mt19937& rng, size_t n, double half_extent) {
  std::uniform_real_distribution<double> u(-half_extent, half_extent);
  std::vector<Eigen::Vector3d> pts(n);
  for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
  return pts;
}

/// Points on `planes` random planes through a box of +-half_extent, with Gaussian noise sigma (m).
inline std::vector<Eigen::Vector3d> plane_points(std::mt19937& rng, size_t n, int planes, double half_extent,
                                                 double sigma) {
  std::uniform_real_distribution<double> u(-half_extent, half_extent);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k < planes; ++k) {
    const Eigen::Vector3d normal = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3d origin(u(rng) * 0.5, u(rng) * 0.5, u(rng) * 0.5);
    const Eigen::Vector3d a = normal.unitOrthogonal();
    const Eigen::Vector3d b = normal.cross(a);
    for (size_t i = 0; i < n / static_cast<size_t>(planes); ++i) {
      pts.push_back(origin + u(rng) * a + u(rng) * b + sigma * g(rng) * normal);
    }
  }
  return pts;
}

inline Keyframe keyframe(uint64_t id, const Pose& T, std::shared_ptr<PointCloud> cloud) {
  Keyframe kf;
  kf.id = id;
  kf.T_world_body = T;
  kf.cloud_body = std::move(cloud);
  return kf;
}

using KeyTuple = std::tuple<int, int64_t, int64_t, int64_t>;
inline KeyTuple tuple_of(const VoxelKey& k) { return {k.depth, k.x, k.y, k.z}; }

/// Every node of the map by key.
inline std::map<KeyTuple, NodeView> nodes_of(const SurfelMap& map) {
  std::map<KeyTuple, NodeView> out;
  map.for_each_node([&](const NodeView& v) { out.emplace(tuple_of(v.key), v); });
  return out;
}

/// Brute force: the world points of every keyframe grouped by voxel at each stored depth, and their
/// moments computed directly (two-pass) relative to the voxel centre.
inline std::map<KeyTuple, Moments> brute_force_moments(const SurfelMap& map) {
  std::map<KeyTuple, std::vector<Eigen::Vector3d>> groups;
  const auto& o = map.options();
  for (uint64_t id : map.keyframe_ids()) {
    const Keyframe& kf = *map.find_keyframe(id);
    for (const Point& q : kf.cloud_body->points) {
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) continue;
      const Eigen::Vector3d w = kf.T_world_body * q.xyz_d();
      for (int d = o.depth_min(); d <= o.depth_max; ++d) groups[tuple_of(map.voxel_of(w, d))].push_back(w);
    }
  }
  std::map<KeyTuple, Moments> out;
  for (auto& [key, pts] : groups) {
    const VoxelKey k{std::get<0>(key), std::get<1>(key), std::get<2>(key), std::get<3>(key)};
    const Eigen::Vector3d c = voxel_centre(k, o.leaf_size);
    for (auto& p : pts) p -= c;
    out.emplace(key, Moments::of_points(pts.data(), pts.size()));
  }
  return out;
}

inline double max_abs_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace slict::mapping::test
