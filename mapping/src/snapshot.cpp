// SurfelMap::snapshot / from_snapshot: the map as plain data and back, with consistency checks.
#include <algorithm>
#include <cmath>
#include <string>

#include "map_impl.hpp"
#include "query.hpp"

namespace slict::mapping {

MapSnapshot SurfelMap::snapshot() const {
  const detail::NodeStore& store = impl_->store;
  MapSnapshot snap;
  snap.leaf_size = impl_->options.leaf_size;
  snap.depth_max = impl_->options.depth_max;
  snap.keep_leaves = impl_->options.keep_leaves;
  detail::visit_nodes(store, [&](const VoxelKey& k, uint32_t slot) {
    snap.nodes.push_back({k, store.level(k.depth).moments(slot).to_moments()});
  });
  for (const auto& [id, kf] : impl_->keyframes) snap.keyframes.push_back(kf);
  return snap;
}

namespace {

std::string name(const VoxelKey& k) {
  return "node (depth " + std::to_string(k.depth) + ", " + std::to_string(k.x) + ", " + std::to_string(k.y) + ", " +
         std::to_string(k.z) + ")";
}

Error corrupt(const std::string& what) { return make_error(ErrorCode::kCorrupt, "map snapshot: " + what); }

Status check_record(const NodeRecord& r, const detail::NodeStore& store) {
  if (r.key.depth < store.depth_min || r.key.depth > store.depth_max) {
    return corrupt(name(r.key) + " has a depth outside [" + std::to_string(store.depth_min) + ", " +
                   std::to_string(store.depth_max) + "]");
  }
  const int up = store.depth_max - r.key.depth;
  for (int64_t c : {r.key.x >> up, r.key.y >> up, r.key.z >> up}) {
    if (c <= -detail::kTopCoordLimit || c >= detail::kTopCoordLimit) return corrupt(name(r.key) + " is out of range");
  }
  const Moments& m = r.moments;
  if (!(m.n >= 1) || m.n != std::floor(m.n) || m.n > 9.0e15) {
    return corrupt(name(r.key) + " has a point count that is not a positive integer");
  }
  if (!m.s.allFinite() || !m.c.allFinite()) return corrupt(name(r.key) + " has non-finite moments");
  return ok_status();
}

/// Links the node under its parent (or the top hash) and stores its moments.
Status place(detail::NodeStore& store, const NodeRecord& r) {
  detail::Level& level = store.level(r.key.depth);
  uint32_t* link = nullptr;
  if (r.key.depth == store.depth_max) {
    const auto [it, inserted] = store.top.try_emplace(detail::pack_top(r.key.x, r.key.y, r.key.z), detail::kNoNode);
    if (!inserted) return corrupt(name(r.key) + " appears twice");
    link = &it.value();
  } else {
    const VoxelKey parent = r.key.parent();
    const uint32_t p = store.find(parent);
    if (p == detail::kNoNode) return corrupt(name(r.key) + " has no parent " + name(parent));
    link = &store.level(parent.depth).links(p).child[detail::octant_of(r.key)];
    if (*link != detail::kNoNode) return corrupt(name(r.key) + " appears twice");
  }
  const uint32_t slot = level.allocate();
  *link = slot;
  level.moments(slot) = detail::NodeMoments::from(r.moments);
  if (level.has_cache) level.cache(slot).tag = detail::stale_tag(r.moments.n);
  return ok_status();
}

/// Each parent's N must equal the sum of its children's N.
Status check_counts(const detail::NodeStore& store) {
  Status status;
  detail::visit_nodes(store, [&](const VoxelKey& k, uint32_t slot) {
    if (!status || k.depth == store.depth_min) return;
    double sum = 0;
    for (uint32_t c : store.level(k.depth).links(slot).child) {
      if (c != detail::kNoNode) sum += store.level(k.depth - 1).moments(c).n;
    }
    const double n = store.level(k.depth).moments(slot).n;
    if (sum != n) {
      status = corrupt(name(k) + " holds " + std::to_string(n) + " points but its children hold " + std::to_string(sum));
    }
  });
  return status;
}

}  // namespace

Result<SurfelMap> SurfelMap::from_snapshot(const MapSnapshot& snap, const AssociationOptions& association) {
  SurfelMapOptions options;
  options.leaf_size = snap.leaf_size;
  options.depth_max = snap.depth_max;
  options.keep_leaves = snap.keep_leaves;
  options.association = association;
  if (Status s = options.validate(); !s) return s.error().wrap("map snapshot");
  SLICT_ASSIGN_OR_RETURN(SurfelMap map, create(options));
  Impl& m = *map.impl_;
  std::vector<const NodeRecord*> order;
  order.reserve(snap.nodes.size());
  for (const NodeRecord& r : snap.nodes) {
    SLICT_RETURN_IF_ERROR(check_record(r, m.store));
    order.push_back(&r);
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const NodeRecord* a, const NodeRecord* b) { return a->key.depth > b->key.depth; });
  for (const NodeRecord* r : order) SLICT_RETURN_IF_ERROR(place(m.store, *r));
  SLICT_RETURN_IF_ERROR(check_counts(m.store));
  uint64_t in_nodes = 0;
  for (const auto& [packed, slot] : m.store.top) {
    in_nodes += static_cast<uint64_t>(m.store.level(m.store.depth_max).moments(slot).n);
  }
  for (const Keyframe& kf : snap.keyframes) {
    if (!kf.cloud_body) return corrupt("keyframe " + std::to_string(kf.id) + " has no cloud");
    if (!m.keyframes.emplace(kf.id, kf).second) return corrupt("keyframe " + std::to_string(kf.id) + " appears twice");
    for (const Point& p : kf.cloud_body->points) {
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) ++m.points;
    }
  }
  if (m.points != in_nodes) {
    return corrupt("the keyframes hold " + std::to_string(m.points) + " finite points but the nodes hold " +
                   std::to_string(in_nodes));
  }
  return map;
}

}  // namespace slict::mapping
