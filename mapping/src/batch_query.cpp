// SurfelMap::associate_batch: the association of a whole scan. Points are visited in Morton order of
// their 4-leaf cells (neighbours touch the same nodes while those are in cache), in parallel blocks;
// the results are then laid out in the input order.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "map_impl.hpp"
#include "morton.hpp"
#include "query.hpp"

namespace slict::mapping {

namespace {

constexpr size_t kBlock = 1024;
constexpr int kIndexBits = 24;       // points per batch sorted; larger batches keep their order
constexpr int kCellBits = 13;        // per axis: cells beyond 2^13 from the batch's corner are clamped

template <class F>
void for_blocks(size_t blocks, F&& f) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks, 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t b = r.begin(); b < r.end(); ++b) f(b);
  });
}

/// LSD radix sort of packed (cell code << kIndexBits | index) keys by their code bits.
void sort_by_code(std::vector<uint64_t>& a, std::vector<uint64_t>& tmp) {
  constexpr int kDigit = 13;
  constexpr size_t kBuckets = size_t{1} << kDigit;
  tmp = a;  // same size (a resize here trips GCC 12's -Wnull-dereference at -O3)
  std::vector<uint32_t> hist(kBuckets);
  for (int shift = kIndexBits; shift < kIndexBits + 3 * kCellBits; shift += kDigit) {
    std::fill(hist.begin(), hist.end(), 0u);
    for (uint64_t k : a) ++hist[(k >> shift) & (kBuckets - 1)];
    uint32_t sum = 0;
    for (uint32_t& h : hist) {
      const uint32_t c = h;
      h = sum;
      sum += c;
    }
    for (uint64_t k : a) tmp[hist[(k >> shift) & (kBuckets - 1)]++] = k;
    a.swap(tmp);
  }
}

/// Packed keys of the points in Morton order of their cells (edge `cell`, from the batch's lower corner).
void spatial_order(std::span<const Eigen::Vector3d> f, double cell, std::vector<uint64_t>& keys,
                   std::vector<uint64_t>& tmp) {
  const size_t n = f.size();
  keys.resize(n);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  for (const auto& p : f) {
    if (p.allFinite()) lo = lo.cwiseMin(p);
  }
  const double inv = 1.0 / cell;
  constexpr double kMaxCell = double((1 << kCellBits) - 1);
  for (size_t i = 0; i < n; ++i) {
    uint64_t u[3] = {0, 0, 0};
    if (f[i].allFinite()) {
      for (int a = 0; a < 3; ++a) {
        u[a] = static_cast<uint64_t>(std::min(kMaxCell, std::floor((f[i][a] - lo[a]) * inv)));
      }
    }
    keys[i] = (detail::morton3(u[0], u[1], u[2]) << kIndexBits) | i;
  }
  sort_by_code(keys, tmp);
}

}  // namespace

void SurfelMap::associate_batch(std::span<const Eigen::Vector3d> f_world, std::span<const double> range,
                                const AssociationOptions& options, AssociationBatch& out) const {
  const size_t n = f_world.size();
  const size_t blocks = (n + kBlock - 1) / kBlock;
  const bool has_range = range.size() == n;
  const detail::NodeStore& store = impl_->store;
  auto& parts = out.block_scratch;
  if (parts.size() < blocks) parts.resize(blocks);
  auto& order = out.order_scratch;
  auto& where = out.where_scratch;  // per input point: block, start in the block's matches
  const bool sorted = n < (size_t{1} << kIndexBits);
  if (sorted) {
    std::vector<uint64_t> tmp;
    spatial_order(f_world, 4 * store.edge(0), order, tmp);
  }
  const uint64_t index_mask = (uint64_t{1} << kIndexBits) - 1;
  out.offsets.assign(n + 1, 0);
  where.resize(2 * n);
  for_blocks(blocks, [&](size_t b) {
    auto& part = parts[b];
    part.clear();
    const size_t end = std::min(n, (b + 1) * kBlock);
    for (size_t k = b * kBlock; k < end; ++k) {
      const size_t i = sorted ? static_cast<size_t>(order[k] & index_mask) : k;
      const size_t before = part.size();
      detail::associate_tree(store, f_world[i], has_range ? range[i] : 0.0, options, part);
      out.offsets[i + 1] = static_cast<uint32_t>(part.size() - before);
      where[2 * i] = static_cast<uint32_t>(b);
      where[2 * i + 1] = static_cast<uint32_t>(before);
    }
  });
  for (size_t i = 0; i < n; ++i) out.offsets[i + 1] += out.offsets[i];
  out.matches.resize(out.offsets[n]);
  for_blocks(blocks, [&](size_t b) {
    const size_t end = std::min(n, (b + 1) * kBlock);
    for (size_t i = b * kBlock; i < end; ++i) {
      const auto& part = parts[where[2 * i]];
      const auto first = part.begin() + where[2 * i + 1];
      std::copy(first, first + (out.offsets[i + 1] - out.offsets[i]), out.matches.begin() + out.offsets[i]);
    }
  });
}

}  // namespace slict::mapping
