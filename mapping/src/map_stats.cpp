// SurfelMap::stats and refresh_surfels: whole-map passes.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "map_impl.hpp"
#include "query.hpp"

namespace slict::mapping {

namespace {

struct NodeRef {
  int depth;
  uint32_t slot;
};

std::vector<NodeRef> all_nodes(const detail::NodeStore& store) {
  std::vector<NodeRef> nodes;
  detail::visit_nodes(store, [&](const VoxelKey& k, uint32_t slot) {
    if (store.level(k.depth).has_cache) nodes.push_back({k.depth, slot});
  });
  return nodes;
}

}  // namespace

void SurfelMap::refresh_surfels() const {
  const detail::NodeStore& store = impl_->store;
  const std::vector<NodeRef> nodes = all_nodes(store);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nodes.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) detail::cached_surfel(store.level(nodes[i].depth), nodes[i].slot);
  });
}

MapStats SurfelMap::stats() const {
  const detail::NodeStore& store = impl_->store;
  const AssociationOptions& o = impl_->options.association;
  MapStats s;
  s.points = impl_->points;
  s.keyframes = impl_->keyframes.size();
  for (int d = store.depth_min; d <= store.depth_max; ++d) s.levels.push_back({d, store.level(d).live, 0});
  refresh_surfels();
  detail::visit_nodes(store, [&](const VoxelKey& k, uint32_t slot) {
    const detail::Level& level = store.level(k.depth);
    if (level.moments(slot).n < o.min_points) return;
    const double rho = level.has_cache ? static_cast<double>(detail::cached_surfel(level, slot).planarity)
                                       : surfel_from_moments(level.moments(slot).to_moments(), Eigen::Vector3d::Zero(), 0).planarity;
    if (rho > o.planarity_threshold(k.depth)) {
      ++s.levels[static_cast<size_t>(k.depth - store.depth_min)].planar;
    }
  });
  s.node_bytes = store.bytes();
  for (const auto& [id, kf] : impl_->keyframes) {
    s.keyframe_bytes += sizeof(Keyframe) + (kf.cloud_body ? kf.cloud_body->points.capacity() * sizeof(Point) : 0);
  }
  return s;
}

}  // namespace slict::mapping
