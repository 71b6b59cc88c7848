// SurfelMap::for_each_node_in_box: the octree's own traversal of the nodes whose cube meets a box.
#include <algorithm>
#include <cmath>

#include "map_impl.hpp"

namespace slict::mapping {

namespace {

/// Closed cubes [lo_a, hi_a] and [lo_b, hi_b] meet.
bool meets(const Eigen::Vector3d& lo_a, const Eigen::Vector3d& hi_a, const Eigen::Vector3d& lo_b,
           const Eigen::Vector3d& hi_b) {
  return (lo_a.array() <= hi_b.array()).all() && (lo_b.array() <= hi_a.array()).all();
}

struct BoxWalk {
  const detail::NodeStore& store;
  Eigen::Vector3d lo, hi;
  int finest;
  const std::function<void(const NodeView&)>& visit;

  void descend(const VoxelKey& key, uint32_t slot) const {
    if (!meets(voxel_lower(key, store.leaf_size), voxel_upper(key, store.leaf_size), lo, hi)) return;
    visit(NodeView{key, voxel_centre(key, store.leaf_size), store.level(key.depth).moments(slot).to_moments()});
    if (key.depth <= std::max(finest, store.depth_min)) return;
    const detail::NodeLinks& links = store.level(key.depth).links(slot);
    for (unsigned o = 0; o < 8; ++o) {
      if (links.child[o] != detail::kNoNode) descend(detail::child_key(key, o), links.child[o]);
    }
  }
};

}  // namespace

void SurfelMap::for_each_node_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int finest_depth,
                                     const std::function<void(const NodeView&)>& visit) const {
  const detail::NodeStore& store = impl_->store;
  if (!lo.allFinite() || !hi.allFinite() || !(lo.array() <= hi.array()).all() || finest_depth > store.depth_max) return;
  const BoxWalk walk{store, lo, hi, finest_depth, visit};
  // The top voxels the box spans (one more each side against rounding), clamped to the map's range; walked
  // by coordinate when there are fewer of them than top nodes, else every top node is tested.
  const double e = store.edge(store.depth_max);
  const double limit = static_cast<double>(detail::kTopCoordLimit - 1);
  int64_t k0[3], k1[3];
  double span = 1;
  for (int a = 0; a < 3; ++a) {
    k0[a] = static_cast<int64_t>(std::clamp(std::floor(lo[a] / e) - 1, -limit, limit));
    k1[a] = static_cast<int64_t>(std::clamp(std::floor(hi[a] / e) + 1, -limit, limit));
    span *= static_cast<double>(k1[a] - k0[a] + 1);
  }
  if (span > static_cast<double>(store.top.size())) {
    for (const auto& [packed, slot] : store.top) {
      const auto t = detail::unpack_top(packed);
      walk.descend(VoxelKey{store.depth_max, t[0], t[1], t[2]}, slot);
    }
    return;
  }
  for (int64_t x = k0[0]; x <= k1[0]; ++x) {
    for (int64_t y = k0[1]; y <= k1[1]; ++y) {
      for (int64_t z = k0[2]; z <= k1[2]; ++z) {
        const auto it = store.top.find(detail::pack_top(x, y, z));
        if (it != store.top.end()) walk.descend(VoxelKey{store.depth_max, x, y, z}, it->second);
      }
    }
  }
}

}  // namespace slict::mapping
