#include "apply.hpp"

#include <atomic>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace slict::mapping::detail {

namespace {

constexpr size_t kAhead = 16;  // runs prefetched ahead

inline void prefetch(const void* p) { __builtin_prefetch(p, 1, 3); }

Error inconsistent(const Batch& batch, int depth, const BatchNode& run, const std::string& what) {
  const VoxelKey k = batch.key_of(depth, run.code);
  return make_error(ErrorCode::kFailed, "surfel map is inconsistent: voxel (depth " + std::to_string(depth) + ", " +
                                            std::to_string(k.x) + ", " + std::to_string(k.y) + ", " +
                                            std::to_string(k.z) + ") " + what);
}

constexpr size_t kGrain = 4096;  // runs per parallel task

template <class F>
void for_ranges(size_t n, F&& f) {
  if (n <= kGrain) {
    f(size_t{0}, n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kGrain),
                    [&](const tbb::blocked_range<size_t>& r) { f(r.begin(), r.end()); });
}

/// eq. (4) for every run of one depth, into the slots found for them. Runs have distinct nodes, so the
/// merges run in parallel.
void merge_depth(Level& level, const std::vector<BatchNode>& runs, const std::vector<uint32_t>& slots) {
  for_ranges(runs.size(), [&](size_t begin, size_t end) {
    for (size_t r = begin; r < end; ++r) {
      if (r + kAhead < end) {
        prefetch(&level.moments(slots[r + kAhead]));
        if (level.has_cache) prefetch(&level.cache(slots[r + kAhead]));
      }
      NodeMoments& m = level.moments(slots[r]);
      merge_packed(m, runs[r].moments);
      if (level.has_cache) level.cache(slots[r]).tag = stale_tag(m.n);
    }
  });
}

/// Slots of the runs one depth finer. Existing children are looked up in parallel; missing ones are
/// created afterwards in order (when `create`; otherwise their slot is kNoNode and false is returned).
bool child_slots(NodeStore& store, int depth, const Batch& batch, const std::vector<uint32_t>& slots,
                 std::vector<uint32_t>& out, bool create) {
  Level& level = store.level(depth);
  Level& finer = store.level(depth - 1);
  const auto& fine = batch.runs(depth - 1);
  out.resize(fine.size());
  std::atomic<bool> missing{false};
  for_ranges(fine.size(), [&](size_t begin, size_t end) {
    bool any = false;
    for (size_t k = begin; k < end; ++k) {
      if (k + kAhead < end) prefetch(&level.links(slots[fine[k + kAhead].parent]));
      out[k] = level.links(slots[fine[k].parent]).child[fine[k].code & 7];
      any = any || out[k] == kNoNode;
    }
    if (any) missing.store(true, std::memory_order_relaxed);
  });
  if (!missing.load()) return true;
  if (!create) return false;
  for (size_t k = 0; k < fine.size(); ++k) {
    if (out[k] != kNoNode) continue;
    out[k] = finer.allocate();
    level.links(slots[fine[k].parent]).child[fine[k].code & 7] = out[k];
  }
  return true;
}

void release_subtree(NodeStore& store, int depth, uint32_t slot) {
  Level& level = store.level(depth);
  if (level.has_links) {
    for (uint32_t& c : level.links(slot).child) {
      if (c != kNoNode) release_subtree(store, depth - 1, c);
      c = kNoNode;
    }
  }
  level.release(slot);
}

}  // namespace

void apply_add(NodeStore& store, Batch& batch) {
  const int top = store.depth_max;
  const auto& top_runs = batch.runs(top);
  auto& top_slots = batch.slots(top);
  top_slots.resize(top_runs.size());
  for (size_t r = 0; r < top_runs.size(); ++r) {
    const VoxelKey k = batch.key_of(top, top_runs[r].code);
    const auto [it, inserted] = store.top.try_emplace(pack_top(k.x, k.y, k.z), kNoNode);
    if (inserted) it.value() = store.level(top).allocate();
    top_slots[r] = it->second;
  }
  for (int d = top; d >= store.depth_min; --d) {
    if (d > store.depth_min) child_slots(store, d, batch, batch.slots(d), batch.slots(d - 1), true);
    merge_depth(store.level(d), batch.runs(d), batch.slots(d));
  }
}

Status apply_subtract(NodeStore& store, Batch& batch) {
  const int top = store.depth_max;
  // Find every node and check its count before changing anything.
  const auto& top_runs = batch.runs(top);
  auto& top_slots = batch.slots(top);
  top_slots.resize(top_runs.size());
  for (size_t r = 0; r < top_runs.size(); ++r) {
    const VoxelKey k = batch.key_of(top, top_runs[r].code);
    const auto it = store.top.find(pack_top(k.x, k.y, k.z));
    if (it == store.top.end()) return inconsistent(batch, top, top_runs[r], "is missing");
    top_slots[r] = it->second;
  }
  for (int d = top; d >= store.depth_min; --d) {
    const auto& runs = batch.runs(d);
    const auto& slots = batch.slots(d);
    for (size_t r = 0; r < runs.size(); ++r) {
      const double n = store.level(d).moments(slots[r]).n;
      if (n < runs[r].moments.n) {
        return inconsistent(batch, d, runs[r], "holds " + std::to_string(n) + " points, fewer than the " +
                                                   std::to_string(runs[r].moments.n) + " to subtract");
      }
    }
    if (d > store.depth_min && !child_slots(store, d, batch, slots, batch.slots(d - 1), false)) {
      return make_error(ErrorCode::kFailed, "surfel map is inconsistent: a voxel of depth " + std::to_string(d - 1) +
                                                " to subtract from is missing");
    }
  }
  // eq. (5) everywhere, then remove the nodes left empty, finest first (their parents are still linked).
  for (int d = top; d >= store.depth_min; --d) {
    Level& level = store.level(d);
    const auto& runs = batch.runs(d);
    const auto& slots = batch.slots(d);
    for (size_t r = 0; r < runs.size(); ++r) {
      if (r + kAhead < runs.size()) prefetch(&level.moments(slots[r + kAhead]));
      NodeMoments& m = level.moments(slots[r]);
      subtract_packed(m, runs[r].moments);
      if (level.has_cache) level.cache(slots[r]).tag = stale_tag(m.n);
    }
  }
  for (int d = store.depth_min; d <= top; ++d) {
    Level& level = store.level(d);
    const auto& runs = batch.runs(d);
    const auto& slots = batch.slots(d);
    for (size_t r = 0; r < runs.size(); ++r) {
      if (level.moments(slots[r]).n != 0) continue;
      release_subtree(store, d, slots[r]);  // its children are empty too, and already released
      if (d == top) {
        const VoxelKey k = batch.key_of(top, runs[r].code);
        store.top.erase(pack_top(k.x, k.y, k.z));
      } else {
        store.level(d + 1).links(batch.slots(d + 1)[runs[r].parent]).child[runs[r].code & 7] = kNoNode;
      }
    }
  }
  return ok_status();
}

}  // namespace slict::mapping::detail
