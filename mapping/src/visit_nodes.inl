#pragma once
// visit_nodes(): depth-first traversal of the octree (internal). f(const VoxelKey&, uint32_t slot).
#include <algorithm>
#include <utility>

namespace slict::mapping::detail {

template <class F>
void visit_subtree(const NodeStore& store, const VoxelKey& key, uint32_t slot, F& f) {
  f(key, slot);
  if (key.depth == store.depth_min) return;
  const NodeLinks& links = store.level(key.depth).links(slot);
  for (unsigned o = 0; o < 8; ++o) {
    if (links.child[o] != kNoNode) visit_subtree(store, child_key(key, o), links.child[o], f);
  }
}

template <class F>
void visit_nodes(const NodeStore& store, F&& f) {
  std::vector<std::pair<uint64_t, uint32_t>> tops(store.top.begin(), store.top.end());
  std::sort(tops.begin(), tops.end());
  for (const auto& [packed, slot] : tops) {
    const auto t = unpack_top(packed);
    visit_subtree(store, VoxelKey{store.depth_max, t[0], t[1], t[2]}, slot, f);
  }
}

}  // namespace slict::mapping::detail
