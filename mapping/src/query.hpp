#pragma once
// The association query (internal): METHOD.md step 4 over the octree.
#include <vector>

#include "node_store.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace slict::mapping::detail {

/// Cached surfel of a node as the query sees it: mean relative to the voxel centre, normal, rho.
struct CachedSurfel {
  Eigen::Vector3f mean;
  Eigen::Vector3f normal;
  float planarity;
};

/// The cached surfel of node `slot` at `depth`, computing it (and publishing it to the cache when no
/// other thread does) if the node changed since it was last computed. Thread-safe.
CachedSurfel cached_surfel(const Level& level, uint32_t slot);

/// Descends from the coarsest voxels meeting the sphere; appends what the options keep.
void associate_tree(const NodeStore& store, const Eigen::Vector3d& f_world, double range,
                    const AssociationOptions& options, std::vector<SurfelMatch>& out);

/// Tests every node (the brute-force reference); same answer as associate_tree.
void associate_all_nodes(const NodeStore& store, const Eigen::Vector3d& f_world, double range,
                         const AssociationOptions& options, std::vector<SurfelMatch>& out);

/// Visits every live node depth-first from the coarsest depth (top voxels in key order).
template <class F>
void visit_nodes(const NodeStore& store, F&& f);

}  // namespace slict::mapping::detail

#include "visit_nodes.inl"
