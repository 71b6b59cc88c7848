#pragma once
// Plain data of a whole map, for persistence and transport. slict_mapping_io writes it to a file.
#include <vector>

#include "slict/interfaces/types.hpp"
#include "slict/mapping/surfel_math.hpp"
#include "slict/mapping/voxel.hpp"

namespace slict::mapping {

struct NodeRecord {
  VoxelKey key;
  Moments moments;  // S relative to the voxel centre
};

struct MapSnapshot {
  double leaf_size = 0;
  int depth_max = 0;
  bool keep_leaves = false;
  std::vector<NodeRecord> nodes;    // any order
  std::vector<Keyframe> keyframes;  // with their poses at the time of the snapshot
};

}  // namespace slict::mapping
