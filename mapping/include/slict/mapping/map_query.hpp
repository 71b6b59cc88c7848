#pragma once
// Map queries (what the map server's services answer, usable in process): the surfels inside a box or a
// sphere, and the association of a batch of points in the map frame with the map's own two-stage
// association (SurfelMap::associate_batch, the call the odometry makes). Every request is checked first, against the
// map and its MapServiceOptions; an error names what is wrong.
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace slict::mapping {

/// A closed box [min, max] or a closed ball (centre, radius) in the map frame, m.
struct QueryRegion {
  enum class Shape : uint8_t { kBox = 0, kSphere = 1 };
  Shape shape = Shape::kBox;
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();  // kBox
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();                              // kSphere
  double radius = 0;                                                             // kSphere

  static QueryRegion box(const Eigen::Vector3d& min, const Eigen::Vector3d& max);
  static QueryRegion sphere(const Eigen::Vector3d& centre, double radius);
  bool contains(const Eigen::Vector3d& p) const;
  /// The smallest box holding the region.
  Eigen::Vector3d bound_min() const;
  Eigen::Vector3d bound_max() const;
};

/// The surfels whose mean lies in `region`, at `depth` (-1: every depth), of nodes with N >= min_points.
struct SurfelQuery {
  QueryRegion region;
  int depth = -1;
  uint32_t min_points = 1;
};

struct QueriedSurfel {
  VoxelKey key;
  Surfel surfel;  // computed from the node's moments in double precision (NodeView::surfel)
};

/// Errors: a non-finite coordinate or radius, an inverted box (min > max on an axis), an empty one (no
/// volume), a radius <= 0, an extent beyond `options.max_extent`.
Status check_region(const QueryRegion& region, const MapServiceOptions& options);
/// `depth` is one the map stores, or -1 when `allow_all`.
Status check_depth(int depth, const SurfelMapOptions& map, bool allow_all);

/// The octree's own traversal (SurfelMap::for_each_node_in_box), in canonical order (sort_surfels). Checks
/// the query; more than map.options().server.max_surfels answers is an error.
Result<std::vector<QueriedSurfel>> query_surfels(const SurfelMap& map, const SurfelQuery& query);
/// The same answer from a linear scan over every node, without checks: the brute-force reference.
std::vector<QueriedSurfel> query_surfels_exhaustive(const SurfelMap& map, const SurfelQuery& query);
/// Canonical order: depth, then voxel x, y, z.
void sort_surfels(std::vector<QueriedSurfel>& surfels);

/// One point's answer: the surfel the map's association accepts for it (the highest score when several
/// pass, as with keep = all), or none.
struct PointAssociation {
  uint32_t matches = 0;  // surfels that passed both stages
  SurfelMatch best;      // meaningful when matches > 0; best.distance is the residual n^T (f - mu)
};

/// Smallest range (m) an association request may give a point: 0 means none (no range weighting).
inline constexpr double kMinAssociationRange = 1e-3;
/// Errors: more points than options.max_points, `ranges` neither empty nor one per point. Only the counts: a
/// request's sizes are checked with it before anything is allocated for its points.
Status check_association_counts(size_t points, size_t ranges, const MapServiceOptions& options);
/// Errors: check_association_counts', a non-finite point (naming its index), a range that is not finite,
/// negative or in (0, 1 mm).
Status check_association_points(std::span<const Eigen::Vector3d> points, std::span<const double> ranges,
                                const MapServiceOptions& options);
/// Checks, then associates with map.options().association through SurfelMap::associate_batch.
Result<std::vector<PointAssociation>> associate_points(const SurfelMap& map, std::span<const Eigen::Vector3d> points,
                                                       std::span<const double> ranges);
/// The best of a point's matches (highest score; ties: the finer depth, then the smaller |distance|).
PointAssociation best_association(std::span<const SurfelMatch> matches);

}  // namespace slict::mapping
