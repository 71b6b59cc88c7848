#pragma once
// Applying a keyframe's batch to the octree (internal): eq. (4) on add, eq. (5) on subtract, once per
// touched voxel. Depth by depth from the top rather than voxel by voxel down the tree: the nodes of one
// depth are independent of each other, so their memory accesses overlap instead of forming one chain
// of dependent cache misses, and the next runs' nodes are prefetched.
#include "batch.hpp"
#include "node_store.hpp"
#include "slict/interfaces/status.hpp"

namespace slict::mapping::detail {

/// Merges every run of `batch` into its node (eq. 4), creating missing nodes.
void apply_add(NodeStore& store, Batch& batch);

/// Subtracts every run of `batch` from its node (eq. 5) and removes nodes left empty. Checks first that
/// every run has a node holding at least as many points (true for any batch that was added; the
/// keyframe bookkeeping guarantees it) and fails without changing the map otherwise.
Status apply_subtract(NodeStore& store, Batch& batch);

}  // namespace slict::mapping::detail
