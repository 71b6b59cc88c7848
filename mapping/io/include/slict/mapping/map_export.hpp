#pragma once
// Exports of a surfel map (slict_mapping_io): its points and its surfels as PLY or PCD (by the file's
// extension, binary), and an OpenVDB file of one depth.
#include <string>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace slict::mapping {

struct PointExportOptions {
  bool double_coordinates = false;  // x y z as float64 (exact far from the origin) instead of float32
};

/// The map's points in the map frame: x y z, intensity (float32) and keyframe (uint32: the keyframe's
/// id, present when every id fits in 32 bits).
Status write_map_points(const SurfelMap& map, const std::string& path, const PointExportOptions& options = {});

struct SurfelExportOptions {
  int depth = -1;                   // only this depth; -1 for every depth
  int min_points = 1;               // only nodes with N >= min_points
  double min_planarity = -1;        // only nodes with rho > min_planarity (-1: all)
  bool double_coordinates = false;  // mean as float64 instead of float32
};

/// The surfels of the nodes the options select, in the map's node order: what write_surfels() writes
/// and what the mesh and the MCAP surfel cloud are made of.
std::vector<Surfel> select_surfels(const SurfelMap& map, const SurfelExportOptions& options);

/// One row per node: x y z (mean), normal_x normal_y normal_z, planarity, lambda0 lambda1 lambda2
/// (eigenvalues of the covariance, m^2), depth (uint8), count (uint32, saturating).
Status write_surfels(const SurfelMap& map, const std::string& path, const SurfelExportOptions& options = {});

/// An OpenVDB file of the nodes at `depth` (voxel size 2^depth leaf_size; index (x, y, z) is the node
/// key, its centre at world (x + 1/2, y + 1/2, z + 1/2) * size). Grids:
///   count (Float: N, exact up to 2^24), density (Float: N per m^3, a fog volume), planarity (Float),
///   normal (Vec3s), mean_offset (Vec3s: mu - voxel centre, m; exact far from the origin).
/// Only float and Vec3s grids are used, the types python3-openvdb reads.
/// File metadata: slict_leaf_size, slict_depth. Readable by vdb_print and python3-openvdb (pyopenvdb).
Status write_vdb(const SurfelMap& map, const std::string& path, int depth);

}  // namespace slict::mapping

namespace slict::mapping {

/// The exports slict_offline and the map server write into a folder.
struct MapExportSet {
  bool points = true;    // map_points.ply
  bool surfels = true;   // map_surfels.ply (N >= the map's association min_points)
  bool vdb = true;       // map.vdb at depth min(2, depth_max)
  bool native = true;    // map.slictmap (map_file.hpp; loadable again)
  bool mesh = false;     // map_mesh.ply (mesh_ply.hpp: map_surface_mesh; seconds on a large map, so only on request)
};
/// Parses "vdb,ply_points,ply_surfels,native,mesh" (any subset; empty: the default set above; "all": every
/// one, the mesh included); an unknown name is an error naming it.
Result<MapExportSet> parse_map_export_set(const std::string& formats);
/// Writes the chosen exports into `dir` (created when missing); returns the paths written.
Result<std::vector<std::string>> write_map_exports(const SurfelMap& map, const std::string& dir,
                                                   const MapExportSet& set = {});

}  // namespace slict::mapping
