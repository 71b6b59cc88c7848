#pragma once
// SurfelMap's private state (internal), shared by the .cpp files of the class.
#include <map>

#include "batch.hpp"
#include "node_store.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace slict::mapping {

struct SurfelMap::Impl {
  SurfelMapOptions options;
  detail::NodeStore store;
  std::map<uint64_t, Keyframe> keyframes;
  std::map<uint64_t, size_t> released;  // keyframes without their cloud in memory -> that cloud's point count
  uint64_t points = 0;
  detail::Batch batch;       // scratch for the keyframe being added or removed
  detail::Batch batch_move;  // scratch for the new pose of a moved keyframe

  explicit Impl(const SurfelMapOptions& o)
      : options(o), store(o.leaf_size, o.depth_min(), o.depth_max) {}
};

}  // namespace slict::mapping
