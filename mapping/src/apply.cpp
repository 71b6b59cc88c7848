#include "apply.hpp"

#include <string>

namespace slict::mapping::detail {

namespace {

void merge_run(NodeStore& store, const Batch& batch, int depth, const BatchNode& run, uint32_t slot) {
  Level& level = store.level(depth);
  Moments m = level.moments[slot].to_moments();
  merge_into(m, run.moments);  // eq. (4)
  level.moments[slot].set(m);
  level.cache[slot].tag = stale_tag(m.n);
  if (depth == store.depth_min) return;
  const auto& fine = batch.runs(depth - 1);
  for (uint32_t k = run.child_begin; k < run.child_end; ++k) {
    const auto octant = static_cast<unsigned>(fine[k].code & 7);
    uint32_t child = level.links[slot].child[octant];
    if (child == kNoNode) {
      child = store.level(depth - 1).allocate();
      level.links[slot].child[octant] = child;
    }
    merge_run(store, batch, depth - 1, fine[k], child);
  }
}

void release_subtree(NodeStore& store, int depth, uint32_t slot) {
  Level& level = store.level(depth);
  if (level.has_links) {
    for (uint32_t& c : level.links[slot].child) {
      if (c != kNoNode) release_subtree(store, depth - 1, c);
      c = kNoNode;
    }
  }
  level.release(slot);
}

Error inconsistent(const Batch& batch, int depth, const BatchNode& run, const std::string& what) {
  const VoxelKey k = batch.key_of(depth, run.code);
  return make_error(ErrorCode::kFailed, "surfel map is inconsistent: voxel (depth " + std::to_string(depth) + ", " +
                                            std::to_string(k.x) + ", " + std::to_string(k.y) + ", " +
                                            std::to_string(k.z) + ") " + what);
}

/// Returns whether the node is now empty (and must be released by the caller).
Result<bool> subtract_run(NodeStore& store, const Batch& batch, int depth, const BatchNode& run, uint32_t slot) {
  Level& level = store.level(depth);
  Moments m = level.moments[slot].to_moments();
  if (m.n < run.moments.n) {
    return inconsistent(batch, depth, run,
                        "holds " + std::to_string(m.n) + " points, fewer than the " + std::to_string(run.moments.n) +
                            " to subtract");
  }
  subtract_from(m, run.moments);  // eq. (5)
  level.moments[slot].set(m);
  level.cache[slot].tag = stale_tag(m.n);
  if (depth > store.depth_min) {
    const auto& fine = batch.runs(depth - 1);
    for (uint32_t k = run.child_begin; k < run.child_end; ++k) {
      const auto octant = static_cast<unsigned>(fine[k].code & 7);
      const uint32_t child = level.links[slot].child[octant];
      if (child == kNoNode) return inconsistent(batch, depth - 1, fine[k], "is missing");
      SLICT_ASSIGN_OR_RETURN(const bool empty, subtract_run(store, batch, depth - 1, fine[k], child));
      if (empty) {
        release_subtree(store, depth - 1, child);
        level.links[slot].child[octant] = kNoNode;
      }
    }
  }
  return m.n == 0;
}

}  // namespace

void apply_add(NodeStore& store, const Batch& batch) {
  const int top = store.depth_max;
  for (const BatchNode& run : batch.runs(top)) {
    const VoxelKey k = batch.key_of(top, run.code);
    const auto [it, inserted] = store.top.try_emplace(pack_top(k.x, k.y, k.z), kNoNode);
    if (inserted) it.value() = store.level(top).allocate();
    merge_run(store, batch, top, run, it->second);
  }
}

Status apply_subtract(NodeStore& store, const Batch& batch) {
  const int top = store.depth_max;
  for (const BatchNode& run : batch.runs(top)) {
    const VoxelKey k = batch.key_of(top, run.code);
    const auto it = store.top.find(pack_top(k.x, k.y, k.z));
    if (it == store.top.end()) return inconsistent(batch, top, run, "is missing");
    const uint32_t slot = it->second;
    SLICT_ASSIGN_OR_RETURN(const bool empty, subtract_run(store, batch, top, run, slot));
    if (empty) {
      release_subtree(store, top, slot);
      store.top.erase(it);
    }
  }
  return ok_status();
}

}  // namespace slict::mapping::detail
