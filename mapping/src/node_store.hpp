#pragma once
// The octree's storage (internal). One Level per stored depth holds the nodes of that depth in chunked
// pools addressed by a 32-bit slot index. Above the finest stored depth:
//   moments (80 B)        N, S (relative to the voxel centre), C       -- updates
//   cache + links (64 B)  mean - centre, normal, rho (float), N|state, -- queries, and updates' descent
//                         8 child slots; one cache line per node
// At the finest stored depth (most of the nodes; no children) cache and moments share one 128-byte node,
// so an update touches two adjacent cache lines instead of three scattered ones, and a query one. Leaves
// (depth 0, stored only with keep_leaves) are never associated: they hold their moments only (80 B).
// Chunks are never moved, so growing a pool costs no copy and no transient doubling of memory. Only the
// coarsest depth is hashed; children are reached through links, so a lookup below the top costs one
// array access instead of a hash probe.
#include <array>
#include <atomic>
#include <bit>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

#include <tsl/robin_map.h>

#include "slict/interfaces/voxel_hash.hpp"

#include "slict/mapping/surfel_math.hpp"
#include "slict/mapping/voxel.hpp"

namespace slict::mapping::detail {

inline constexpr uint32_t kNoNode = 0xFFFFFFFFu;

/// eq. (3) moments, packed: N, S relative to the voxel centre, C as xx xy xz yy yz zz.
struct NodeMoments {
  double n;
  double s[3];
  double c[6];

  Moments to_moments() const;
  static NodeMoments from(const Moments& m);
};

/// eq. (4) on packed moments (same anchor): the arithmetic of merge_into().
inline void merge_packed(NodeMoments& m, const NodeMoments& n) {
  if (m.n == 0) {
    m = n;
    return;
  }
  const double alpha = 1.0 / (m.n * n.n * (m.n + n.n));
  const double b0 = n.n * m.s[0] - m.n * n.s[0];
  const double b1 = n.n * m.s[1] - m.n * n.s[1];
  const double b2 = n.n * m.s[2] - m.n * n.s[2];
  m.c[0] += n.c[0] + alpha * b0 * b0;
  m.c[1] += n.c[1] + alpha * b0 * b1;
  m.c[2] += n.c[2] + alpha * b0 * b2;
  m.c[3] += n.c[3] + alpha * b1 * b1;
  m.c[4] += n.c[4] + alpha * b1 * b2;
  m.c[5] += n.c[5] + alpha * b2 * b2;
  m.n += n.n;
  for (int a = 0; a < 3; ++a) m.s[a] += n.s[a];
}

/// eq. (5) on packed moments: the arithmetic of subtract_from().
inline void subtract_packed(NodeMoments& i, const NodeMoments& n) {
  i.n -= n.n;
  for (int a = 0; a < 3; ++a) i.s[a] -= n.s[a];
  if (i.n <= 0) {
    i = NodeMoments{};
    return;
  }
  const double alpha = 1.0 / (i.n * n.n * (i.n + n.n));
  const double b0 = n.n * i.s[0] - i.n * n.s[0];
  const double b1 = n.n * i.s[1] - i.n * n.s[1];
  const double b2 = n.n * i.s[2] - i.n * n.s[2];
  i.c[0] -= n.c[0] + alpha * b0 * b0;
  i.c[1] -= n.c[1] + alpha * b0 * b1;
  i.c[2] -= n.c[2] + alpha * b0 * b2;
  i.c[3] -= n.c[3] + alpha * b1 * b1;
  i.c[4] -= n.c[4] + alpha * b1 * b2;
  i.c[5] -= n.c[5] + alpha * b2 * b2;
  if (i.n == 1) {
    for (double& c : i.c) c = 0;  // a single point has no scatter; drop the rounding residue
  }
}

/// What a query reads. `tag` packs min(N, 2^24 - 1) << 8 with a state byte (kStale, kComputing, kValid).
struct NodeCache {
  float mean[3];    // mu - centre, m
  float normal[3];
  float planarity;
  uint32_t tag;
};

inline constexpr uint32_t kStale = 0, kComputing = 1, kValid = 2;
inline constexpr uint32_t kMaxTagCount = (1u << 24) - 1;

inline uint32_t stale_tag(double n) {
  const uint32_t c = n >= double(kMaxTagCount) ? kMaxTagCount : static_cast<uint32_t>(n);
  return (c << 8) | kStale;
}

struct NodeLinks {
  std::array<uint32_t, 8> child;
};

/// A node of the finest stored depth: the query reads the first line, an update both.
struct alignas(64) FinestNode {
  NodeCache cache;
  NodeMoments moments;
};
static_assert(sizeof(FinestNode) == 128);

/// A node above the finest depth: what the query reads, in one cache line.
struct alignas(64) LinkedNode {
  NodeCache cache;
  NodeLinks links;
};

/// Chunk memory, cache-line aligned; chunks of 2 MiB or more are 2 MiB aligned and advised for
/// transparent huge pages, so a growing map takes one page fault per 2 MiB instead of one per 4 KiB.
struct ChunkFree {
  void operator()(void* p) const;
};
void* allocate_chunk(size_t bytes);

/// Chunks of T addressed by slot index; never reallocates existing elements. Chunk sizes double from
/// 1024 to 65536 elements, then stay at 65536, so a small map holds little and a large one wastes little.
template <class T>
class ChunkedPool {
  static_assert(std::is_trivially_default_constructible_v<T> && std::is_trivially_destructible_v<T>);
  static constexpr uint32_t kFirstShift = 10;  // first chunk: 1024 elements
  static constexpr uint32_t kGrowing = 7;      // chunks 0..6 double; from chunk 7 on, 65536 each
  static constexpr uint32_t kFixedShift = kFirstShift + kGrowing - 1;
  static constexpr uint32_t kGrowingSlots = ((1u << kGrowing) - 1) << kFirstShift;

 public:
  T& operator[](uint32_t i) { return at(i); }
  const T& operator[](uint32_t i) const { return const_cast<ChunkedPool*>(this)->at(i); }

  /// Makes slot `i` addressable (slots are handed out in increasing order). Elements are left
  /// uninitialised: Level::allocate() initialises each slot it hands out.
  void ensure(uint32_t i) {
    while (chunk_of(i) >= chunks_.size()) {
      const size_t bytes = chunk_size(static_cast<uint32_t>(chunks_.size())) * sizeof(T);
      chunks_.emplace_back(static_cast<T*>(allocate_chunk(bytes)));
      if (!chunks_.back()) throw std::bad_alloc();
      bytes_ += bytes;
    }
  }
  size_t bytes() const { return bytes_ + chunks_.capacity() * sizeof(void*); }

 private:
  static uint32_t chunk_of(uint32_t i) {
    if (i < kGrowingSlots) return static_cast<uint32_t>(std::bit_width((i >> kFirstShift) + 1u)) - 1;
    return kGrowing + ((i - kGrowingSlots) >> kFixedShift);
  }
  static uint32_t chunk_size(uint32_t c) { return 1u << (c < kGrowing ? kFirstShift + c : kFixedShift); }
  T& at(uint32_t i) {
    if (i < kGrowingSlots) {
      const uint32_t c = static_cast<uint32_t>(std::bit_width((i >> kFirstShift) + 1u)) - 1;
      return chunks_[c].get()[i - (((1u << c) - 1) << kFirstShift)];
    }
    const uint32_t j = i - kGrowingSlots;
    return chunks_[kGrowing + (j >> kFixedShift)].get()[j & ((1u << kFixedShift) - 1)];
  }

  std::vector<std::unique_ptr<T, ChunkFree>> chunks_;
  size_t bytes_ = 0;
};

struct Level {
  int depth = 0;
  bool has_links = false;  // false only at the finest stored depth
  bool has_cache = true;   // false only for leaves (depth 0), which are never associated
  // The caches are filled lazily by const queries (atomic tag protocol, query.cpp), hence mutable.
  ChunkedPool<NodeMoments> moments_pool;   // when has_links or !has_cache
  mutable ChunkedPool<LinkedNode> linked;  // when has_links
  mutable ChunkedPool<FinestNode> finest;  // when !has_links and has_cache
  std::vector<uint32_t> free_slots;
  uint32_t high_water = 0;  // slots ever handed out
  size_t live = 0;

  /// Only when has_cache.
  NodeCache& cache(uint32_t slot) const { return has_links ? linked[slot].cache : finest[slot].cache; }
  NodeMoments& moments(uint32_t slot) { return in_finest() ? finest[slot].moments : moments_pool[slot]; }
  const NodeMoments& moments(uint32_t slot) const { return in_finest() ? finest[slot].moments : moments_pool[slot]; }
  bool in_finest() const { return !has_links && has_cache; }
  NodeLinks& links(uint32_t slot) { return linked[slot].links; }
  const NodeLinks& links(uint32_t slot) const { return linked[slot].links; }

  /// A fresh node: zero moments, stale cache, no children.
  uint32_t allocate();
  void release(uint32_t slot);
  size_t bytes() const;
};

/// Packs coarsest-depth voxel coordinates (each within +-2^20) into one 63-bit key.
inline constexpr int64_t kTopCoordLimit = kVoxelCoordLimit;
inline uint64_t pack_top(int64_t x, int64_t y, int64_t z) { return pack_voxel(x, y, z); }
inline std::array<int64_t, 3> unpack_top(uint64_t k) {
  const auto s = [](uint64_t v) { return static_cast<int64_t>(v & ((uint64_t{1} << 21) - 1)) - kTopCoordLimit; };
  return {s(k >> 42), s(k >> 21), s(k)};
}

using TopKeyHash = VoxelKeyHash;
using TopMap = tsl::robin_map<uint64_t, uint32_t, TopKeyHash>;

/// All levels plus the coarsest-depth hash.
struct NodeStore {
  double leaf_size = 0;
  int depth_min = 0;
  int depth_max = 0;
  std::vector<Level> levels;  // levels[d - depth_min]
  TopMap top;

  NodeStore(double leaf, int dmin, int dmax);
  Level& level(int depth) { return levels[static_cast<size_t>(depth - depth_min)]; }
  const Level& level(int depth) const { return levels[static_cast<size_t>(depth - depth_min)]; }
  double edge(int depth) const { return voxel_edge(leaf_size, depth); }
  /// Largest |coordinate| (m) the map can hold.
  double extent() const { return double(kTopCoordLimit - 1) * edge(depth_max); }

  /// Slot of the node, or kNoNode.
  uint32_t find(const VoxelKey& key) const;
  /// Child slot `octant` (bit 0 x, bit 1 y, bit 2 z) of a node at `depth` > depth_min.
  uint32_t child(int depth, uint32_t slot, unsigned octant) const {
    return level(depth).links(slot).child[octant];
  }
  size_t bytes() const;
};

/// Octant of `child` within its parent: bit 0 x, bit 1 y, bit 2 z.
inline unsigned octant_of(const VoxelKey& child) {
  return static_cast<unsigned>((child.x & 1) | ((child.y & 1) << 1) | ((child.z & 1) << 2));
}
inline VoxelKey child_key(const VoxelKey& parent, unsigned octant) {
  return {parent.depth - 1, 2 * parent.x + (octant & 1), 2 * parent.y + ((octant >> 1) & 1),
          2 * parent.z + ((octant >> 2) & 1)};
}

}  // namespace slict::mapping::detail
