#pragma once
// A triangle mesh as a binary little-endian PLY: element vertex (float x y z, float nx ny nz), element face
// (list uchar int vertex_indices), which any mesh viewer opens (MeshLab, CloudCompare, Blender).
#include <string>

#include "slict/interfaces/status.hpp"
#include "slict/mapping/surface_mesh.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace slict::mapping {

/// Errors: a face index out of range (naming the face), the file cannot be written.
Status write_mesh_ply(const TriangleMesh& mesh, const std::string& path);

/// The map's surface (surface_mesh.hpp) from its planar surfels at map.options().server.mesh_depth
/// (N >= association.min_points, rho above the association's threshold at that depth), longest edge
/// server.mesh_max_edge (0: three voxel edges at that depth).
Result<TriangleMesh> map_surface_mesh(const SurfelMap& map);

}  // namespace slict::mapping
