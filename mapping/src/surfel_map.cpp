#include "slict/mapping/surfel_map.hpp"

#include <string>
#include <unordered_set>
#include <vector>

#include "apply.hpp"
#include "map_impl.hpp"
#include "query.hpp"

namespace slict::mapping {

size_t AssociationBatch::associated_points() const {
  size_t k = 0;
  for (size_t i = 0; i + 1 < offsets.size(); ++i) if (offsets[i + 1] > offsets[i]) ++k;
  return k;
}

SurfelMap::SurfelMap(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SurfelMap::SurfelMap(SurfelMap&&) noexcept = default;
SurfelMap& SurfelMap::operator=(SurfelMap&&) noexcept = default;
SurfelMap::~SurfelMap() = default;

Result<SurfelMap> SurfelMap::create(const SurfelMapOptions& options) {
  SLICT_RETURN_IF_ERROR(options.validate());
  return SurfelMap(std::make_unique<Impl>(options));
}

const SurfelMapOptions& SurfelMap::options() const { return impl_->options; }

namespace {

std::string kf_name(uint64_t id) { return "keyframe " + std::to_string(id); }

Error no_cloud(uint64_t id) {
  return make_error(ErrorCode::kInvalidArgument, kf_name(id) + ": its cloud is not in memory (released)");
}

}  // namespace

Status SurfelMap::insert_keyframe(const Keyframe& keyframe) {
  Impl& m = *impl_;
  if (!keyframe.cloud_body) return make_error(ErrorCode::kInvalidArgument, kf_name(keyframe.id) + ": no cloud");
  if (m.keyframes.count(keyframe.id)) {
    return make_error(ErrorCode::kInvalidArgument, kf_name(keyframe.id) + " is already in the map");
  }
  const auto wrap = [&](const Error& e) { return e.wrap(kf_name(keyframe.id)); };
  if (Status s = m.batch.build(m.store, *keyframe.cloud_body, keyframe.T_world_body); !s) return wrap(s.error());
  detail::apply_add(m.store, m.batch);
  m.points += m.batch.points();
  m.keyframes.emplace(keyframe.id, keyframe);
  return ok_status();
}

Status SurfelMap::move_keyframe(uint64_t id, const Pose& T_world_body) {
  Impl& m = *impl_;
  const auto it = m.keyframes.find(id);
  if (it == m.keyframes.end()) return make_error(ErrorCode::kNotFound, kf_name(id) + " is not in the map");
  if (!it->second.cloud_body) return no_cloud(id);
  const auto wrap = [&](const Error& e) { return e.wrap(kf_name(id)); };
  const PointCloud& cloud = *it->second.cloud_body;
  // Build both batches first: a new pose out of range leaves the map untouched.
  if (Status s = m.batch_move.build(m.store, cloud, T_world_body); !s) return wrap(s.error());
  if (Status s = m.batch.build(m.store, cloud, it->second.T_world_body); !s) return wrap(s.error());
  if (Status s = detail::apply_subtract(m.store, m.batch); !s) return wrap(s.error());
  detail::apply_add(m.store, m.batch_move);
  it->second.T_world_body = T_world_body;
  return ok_status();
}

Status SurfelMap::move_keyframes(std::span<const std::pair<uint64_t, Pose>> moves) {
  Impl& m = *impl_;
  std::vector<detail::PlacedCloud> before, after;
  std::vector<Keyframe*> moved;
  before.reserve(moves.size());
  after.reserve(moves.size());
  moved.reserve(moves.size());
  std::unordered_set<uint64_t> seen;
  for (const auto& [id, T_world_body] : moves) {
    const auto it = m.keyframes.find(id);
    if (it == m.keyframes.end()) return make_error(ErrorCode::kNotFound, kf_name(id) + " is not in the map");
    if (!seen.insert(id).second) return make_error(ErrorCode::kInvalidArgument, kf_name(id) + " is moved twice");
    if (!it->second.cloud_body) return no_cloud(id);
    before.push_back({it->second.cloud_body.get(), it->second.T_world_body});
    after.push_back({it->second.cloud_body.get(), T_world_body});
    moved.push_back(&it->second);
  }
  const auto name = [&](const Error& e) {
    // "cloud k of the batch" names the k-th keyframe of `moves`.
    return e.wrap("moving " + std::to_string(moves.size()) + " keyframes (" + kf_name(moves.front().first) + " first)");
  };
  if (moves.empty()) return ok_status();
  if (Status s = m.batch_move.build(m.store, after); !s) return name(s.error());
  if (Status s = m.batch.build(m.store, before); !s) return name(s.error());
  if (Status s = detail::apply_subtract(m.store, m.batch); !s) return name(s.error());
  detail::apply_add(m.store, m.batch_move);
  for (size_t k = 0; k < moved.size(); ++k) moved[k]->T_world_body = after[k].T_world_cloud;
  return ok_status();
}

Status SurfelMap::remove_keyframe(uint64_t id) {
  Impl& m = *impl_;
  const auto it = m.keyframes.find(id);
  if (it == m.keyframes.end()) return make_error(ErrorCode::kNotFound, kf_name(id) + " is not in the map");
  if (!it->second.cloud_body) return no_cloud(id);
  const auto wrap = [&](const Error& e) { return e.wrap(kf_name(id)); };
  if (Status s = m.batch.build(m.store, *it->second.cloud_body, it->second.T_world_body); !s) return wrap(s.error());
  if (Status s = detail::apply_subtract(m.store, m.batch); !s) return wrap(s.error());
  m.points -= m.batch.points();
  m.keyframes.erase(it);
  m.released.erase(id);
  return ok_status();
}

const Keyframe* SurfelMap::find_keyframe(uint64_t id) const {
  const auto it = impl_->keyframes.find(id);
  return it == impl_->keyframes.end() ? nullptr : &it->second;
}

Status SurfelMap::release_cloud(uint64_t id) {
  Impl& m = *impl_;
  const auto it = m.keyframes.find(id);
  if (it == m.keyframes.end()) return make_error(ErrorCode::kNotFound, kf_name(id) + " is not in the map");
  if (!it->second.cloud_body) return ok_status();
  m.released[id] = it->second.cloud_body->size();
  it->second.cloud_body.reset();
  return ok_status();
}

Status SurfelMap::attach_cloud(uint64_t id, std::shared_ptr<const PointCloud> cloud) {
  Impl& m = *impl_;
  const auto it = m.keyframes.find(id);
  if (it == m.keyframes.end()) return make_error(ErrorCode::kNotFound, kf_name(id) + " is not in the map");
  const auto r = m.released.find(id);
  if (r == m.released.end()) return ok_status();  // its cloud is here
  if (!cloud || cloud->size() != r->second) {
    return make_error(ErrorCode::kInvalidArgument, kf_name(id) + ": the cloud given back has " +
                                                       std::to_string(cloud ? cloud->size() : 0) + " points, it had " +
                                                       std::to_string(r->second));
  }
  it->second.cloud_body = std::move(cloud);
  m.released.erase(r);
  return ok_status();
}

size_t SurfelMap::clouds_in_memory() const { return impl_->keyframes.size() - impl_->released.size(); }

std::vector<uint64_t> SurfelMap::keyframe_ids() const {
  std::vector<uint64_t> ids;
  ids.reserve(impl_->keyframes.size());
  for (const auto& [id, kf] : impl_->keyframes) ids.push_back(id);
  return ids;
}

void SurfelMap::associate(const Eigen::Vector3d& f_world, double range, const AssociationOptions& options,
                          std::vector<SurfelMatch>& out) const {
  detail::associate_tree(impl_->store, f_world, range, options, out);
}

void SurfelMap::associate(const Eigen::Vector3d& f_world, double range, std::vector<SurfelMatch>& out) const {
  associate(f_world, range, impl_->options.association, out);
}

void SurfelMap::associate_exhaustive(const Eigen::Vector3d& f_world, double range, const AssociationOptions& options,
                                     std::vector<SurfelMatch>& out) const {
  detail::associate_all_nodes(impl_->store, f_world, range, options, out);
}

namespace {

NodeView view_of(const detail::NodeStore& store, const VoxelKey& key, uint32_t slot) {
  return {key, voxel_centre(key, store.leaf_size), store.level(key.depth).moments(slot).to_moments()};
}

}  // namespace

void SurfelMap::for_each_node(const std::function<void(const NodeView&)>& visit) const {
  const detail::NodeStore& store = impl_->store;
  detail::visit_nodes(store, [&](const VoxelKey& key, uint32_t slot) { visit(view_of(store, key, slot)); });
}

std::optional<NodeView> SurfelMap::find_node(const VoxelKey& key) const {
  const uint32_t slot = impl_->store.find(key);
  if (slot == detail::kNoNode) return std::nullopt;
  return view_of(impl_->store, key, slot);
}

VoxelKey SurfelMap::voxel_of(const Eigen::Vector3d& p, int depth) const {
  const detail::NodeStore& store = impl_->store;
  // Keyed at the finest stored depth and shifted, exactly as insertion assigns points to voxels.
  const int base = std::min(depth, store.depth_min);
  const double inv = 1.0 / store.edge(base);
  const int up = depth - base;
  if (!(p.cwiseAbs().maxCoeff() < 0x1p62 / inv)) return {depth, 0, 0, 0};  // outside any map's range
  return {depth, floor_to_int(p.x() * inv) >> up, floor_to_int(p.y() * inv) >> up, floor_to_int(p.z() * inv) >> up};
}

}  // namespace slict::mapping
