#pragma once
// Applying a keyframe's batch to the octree (internal): eq. (4) on add, eq. (5) on subtract, once per
// touched voxel, top-down along the batch's runs.
#include "batch.hpp"
#include "node_store.hpp"
#include "slict/interfaces/status.hpp"

namespace slict::mapping::detail {

/// Merges every run of `batch` into its node (eq. 4), creating missing nodes.
void apply_add(NodeStore& store, const Batch& batch);

/// Subtracts every run of `batch` from its node (eq. 5) and removes nodes left empty. Fails when a run
/// has no node or more points than its node (the batch was never added): the map is then inconsistent,
/// which the keyframe bookkeeping rules out.
Status apply_subtract(NodeStore& store, const Batch& batch);

}  // namespace slict::mapping::detail
