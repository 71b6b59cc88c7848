// SurfelMap::associate_batch: the association of a whole scan, parallel over blocks of points.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "map_impl.hpp"
#include "query.hpp"

namespace slict::mapping {

void SurfelMap::associate_batch(std::span<const Eigen::Vector3d> f_world, std::span<const double> range,
                                const AssociationOptions& options, AssociationBatch& out) const {
  constexpr size_t kBlock = 1024;
  const size_t n = f_world.size();
  const size_t blocks = (n + kBlock - 1) / kBlock;
  const bool has_range = range.size() == n;
  auto& parts = out.block_scratch;
  if (parts.size() < blocks) parts.resize(blocks);
  out.offsets.assign(n + 1, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks, 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t b = r.begin(); b < r.end(); ++b) {
      auto& part = parts[b];
      part.clear();
      const size_t end = std::min(n, (b + 1) * kBlock);
      for (size_t i = b * kBlock; i < end; ++i) {
        const size_t before = part.size();
        detail::associate_tree(impl_->store, f_world[i], has_range ? range[i] : 0.0, options, part);
        out.offsets[i + 1] = static_cast<uint32_t>(part.size() - before);
      }
    }
  });
  for (size_t i = 0; i < n; ++i) out.offsets[i + 1] += out.offsets[i];
  out.matches.resize(out.offsets[n]);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks, 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t b = r.begin(); b < r.end(); ++b) {
      std::copy(parts[b].begin(), parts[b].end(), out.matches.begin() + out.offsets[b * kBlock]);
    }
  });
}

}  // namespace slict::mapping
