#include "node_store.hpp"

#include <sys/mman.h>

#include <cstdlib>

namespace slict::mapping::detail {

namespace {
constexpr size_t kHugePage = size_t{2} << 20;
}  // namespace

void ChunkFree::operator()(void* p) const { std::free(p); }

void* allocate_chunk(size_t bytes) {
  if (bytes < kHugePage) return std::aligned_alloc(64, (bytes + 63) / 64 * 64);
  const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, rounded);
  if (p != nullptr) madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure just means small pages
  return p;
}

Moments NodeMoments::to_moments() const {
  Moments m;
  m.n = n;
  m.s = Eigen::Vector3d(s[0], s[1], s[2]);
  m.c << c[0], c[1], c[2],  //
      c[1], c[3], c[4],     //
      c[2], c[4], c[5];
  return m;
}

NodeMoments NodeMoments::from(const Moments& m) {
  return {m.n, {m.s[0], m.s[1], m.s[2]}, {m.c(0, 0), m.c(0, 1), m.c(0, 2), m.c(1, 1), m.c(1, 2), m.c(2, 2)}};
}

uint32_t Level::allocate() {
  uint32_t slot;
  if (!free_slots.empty()) {
    slot = free_slots.back();
    free_slots.pop_back();
  } else {
    slot = high_water++;
    if (in_finest()) {
      finest.ensure(slot);
    } else {
      moments_pool.ensure(slot);
      if (has_links) linked.ensure(slot);
    }
  }
  moments(slot) = NodeMoments{};
  if (has_cache) cache(slot) = NodeCache{};
  if (has_links) links(slot).child.fill(kNoNode);
  ++live;
  return slot;
}

void Level::release(uint32_t slot) {
  free_slots.push_back(slot);
  --live;
}

size_t Level::bytes() const {
  return moments_pool.bytes() + linked.bytes() + finest.bytes() + free_slots.capacity() * sizeof(uint32_t);
}

NodeStore::NodeStore(double leaf, int dmin, int dmax) : leaf_size(leaf), depth_min(dmin), depth_max(dmax) {
  for (int d = dmin; d <= dmax; ++d) {
    Level l;
    l.depth = d;
    l.has_links = d > dmin;
    l.has_cache = d > 0;
    levels.push_back(std::move(l));
  }
}

uint32_t NodeStore::find(const VoxelKey& key) const {
  if (key.depth < depth_min || key.depth > depth_max) return kNoNode;
  const int up = depth_max - key.depth;
  const int64_t tx = key.x >> up, ty = key.y >> up, tz = key.z >> up;
  if (tx <= -kTopCoordLimit || tx >= kTopCoordLimit || ty <= -kTopCoordLimit || ty >= kTopCoordLimit ||
      tz <= -kTopCoordLimit || tz >= kTopCoordLimit) {
    return kNoNode;
  }
  const auto it = top.find(pack_top(tx, ty, tz));
  if (it == top.end()) return kNoNode;
  uint32_t slot = it->second;
  for (int d = depth_max; d > key.depth && slot != kNoNode; --d) {
    const int shift = d - 1 - key.depth;
    const auto o = static_cast<unsigned>(((key.x >> shift) & 1) | (((key.y >> shift) & 1) << 1) |
                                         (((key.z >> shift) & 1) << 2));
    slot = child(d, slot, o);
  }
  return slot;
}

size_t NodeStore::bytes() const {
  // A robin_map bucket: the (key, slot) pair (16 B) plus its probe distance and flag, padded to 24 B.
  size_t b = top.bucket_count() * 24;
  for (const Level& l : levels) b += l.bytes();
  return b;
}

}  // namespace slict::mapping::detail
