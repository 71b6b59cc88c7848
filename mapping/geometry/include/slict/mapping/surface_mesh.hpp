#pragma once
// A triangle mesh of the map's surface, reconstructed from surfel means and normals with CGAL's advancing
// front surface reconstruction (Cohen-Steiner and Da, 2004) over the means, where a candidate triangle is
// refused when an edge is longer than `max_edge` (it would bridge a gap between surfaces) or when its
// normal is more than `max_normal_angle_deg` away from a vertex surfel's normal (it would cut across a
// surface). CGAL stays inside src/surface_mesh.cpp. mapping/README.md says why this method.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"

namespace slict::mapping {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;          // surfel means, map frame, m
  std::vector<Eigen::Vector3d> normals;           // the surfels' unit normals (sign as the surfel has it)
  std::vector<std::array<uint32_t, 3>> faces;     // vertex indices
};

struct MeshOptions {
  double max_edge = 0.6;             // m
  double max_normal_angle_deg = 45;  // between a triangle's normal and each of its vertices' surfel normals
};

/// Errors: a non-finite mean or normal (naming its index), max_edge <= 0, an angle outside (0, 90].
/// Fewer than 4 surfels, or all in one plane, give an empty mesh (no error: nothing to reconstruct).
Result<TriangleMesh> reconstruct_surface(std::span<const Surfel> surfels, const MeshOptions& options);

}  // namespace slict::mapping
