#pragma once
// Options of the multi-scale surfel map and of the point-to-surfel association (METHOD.md "Surfels"
// and step 4; paper Sec. III-D). Defaults marked (ref) are the reference values of METHOD.md.
#include "slict/interfaces/options.hpp"

namespace slict::mapping {

/// What the association query keeps for one point.
enum class AssociationKeep {
  kAll = 0,     ///< every surfel that passes both stages, at every depth
  kFinest = 1,  ///< per depth the surfel nearest to the point, then the finest depth whose score passes
};

/// Two-stage point-to-surfel association (METHOD.md step 4).
/// Stage (a): depth in [depth_min, depth_max], N >= min_points, rho > min_planarity (min_planarity_depth_1
/// at depth 1), and the node's cube meets the sphere of radius `radius` around the point (touching counts).
/// Stage (b): |n^T (f - mu)| < max_distance.
struct AssociationOptions final : Options {
  int depth_min = 1;                  // leaves (depth 0) are never associated
  int depth_max = 6;                  // (ref) D_max
  int min_points = 10;                // (ref) N_min
  double min_planarity = 0.6;         // (ref) rho_min at depths >= 2
  double min_planarity_depth_1 = 0.2; // (ref) rho_min at depth 1
  double radius = 0.1;                // (ref) r, m
  double max_distance = 0.3;          // (ref) d_max, m
  AssociationKeep keep = AssociationKeep::kAll;
  double min_score = 0.1;             // reference code: score (1 - 0.9 |d| / |f_body|) rho must exceed it (kFinest)

  /// rho_min for a node at `depth`.
  double planarity_threshold(int depth) const { return depth == 1 ? min_planarity_depth_1 : min_planarity; }

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

/// Limits and settings of the map server's services (map_query.hpp, mapping/node): a request beyond a limit
/// gets an error reply naming it.
struct MapServiceOptions final : Options {
  double max_extent = 200;    // m: largest box edge or sphere diameter a surfel or region query may span
  int max_surfels = 200000;   // most surfels one reply may hold (more is an error, never a silent truncation)
  int max_points = 100000;    // most points in one association request
  int mesh_depth = 2;         // depth whose surfel means the mesh export reconstructs
  double mesh_max_edge = 0;   // m: longest triangle edge of the mesh; 0: 3 voxel edges at mesh_depth

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

/// The octree's shape. Leaf voxels (depth 0) have edge `leaf_size`; depth d has edge 2^d leaf_size.
struct SurfelMapOptions final : Options {
  double leaf_size = 0.05;            // (ref) l, m (the paper uses 0.1)
  int depth_max = 6;                  // coarsest depth stored: the map has depth_max + 1 levels
  bool keep_leaves = false;           // store depth 0 too (never associated; costs memory and time)
  AssociationOptions association;
  MapServiceOptions server;

  /// Finest depth the map stores (0 with keep_leaves, else 1).
  int depth_min() const { return keep_leaves ? 0 : 1; }

  void describe(FieldVisitor& v) override;
  /// Checks every single-field range (so options built in code are checked too) and the relations:
  /// association.depth_max <= depth_max, depth_max - depth_min() <= 12, server.mesh_depth in
  /// [depth_min(), depth_max].
  Status validate() const override;
};

}  // namespace slict::mapping
