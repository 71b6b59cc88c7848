#include "slict/mapping/mesh_ply.hpp"

#include "slict/mapping/map_export.hpp"

#include <bit>
#include <cstring>
#include <fstream>

#include "slict/mapping/surfel_map.hpp"

namespace slict::mapping {

namespace {

static_assert(std::endian::native == std::endian::little, "the PLY writer assumes a little-endian machine");

template <class T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

}  // namespace

Status write_mesh_ply(const TriangleMesh& mesh, const std::string& path) {
  const size_t nv = mesh.vertices.size();
  if (mesh.normals.size() != nv) {
    return make_error(ErrorCode::kInvalidArgument, "mesh: " + std::to_string(mesh.normals.size()) + " normals for " +
                                                       std::to_string(nv) + " vertices");
  }
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    for (uint32_t v : mesh.faces[f]) {
      if (v >= nv) {
        return make_error(ErrorCode::kInvalidArgument, "mesh: face " + std::to_string(f) + " names vertex " +
                                                           std::to_string(v) + " of " + std::to_string(nv));
      }
    }
  }
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment slict map surface (advancing front over surfel means)\n"
                    "element vertex " + std::to_string(nv) +
                    "\nproperty float x\nproperty float y\nproperty float z\n"
                    "property float nx\nproperty float ny\nproperty float nz\n"
                    "element face " + std::to_string(mesh.faces.size()) +
                    "\nproperty list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + nv * 24 + mesh.faces.size() * 13);
  for (size_t i = 0; i < nv; ++i) {
    for (int a = 0; a < 3; ++a) put(out, static_cast<float>(mesh.vertices[i][a]));
    for (int a = 0; a < 3; ++a) put(out, static_cast<float>(mesh.normals[i][a]));
  }
  for (const auto& f : mesh.faces) {
    put(out, uint8_t{3});
    for (uint32_t v : f) put(out, static_cast<int32_t>(v));
  }
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) return make_error(ErrorCode::kIo, "cannot write '" + path + "'");
  file.write(out.data(), static_cast<std::streamsize>(out.size()));
  if (!file) return make_error(ErrorCode::kIo, "writing '" + path + "' failed");
  return ok_status();
}

Result<TriangleMesh> map_surface_mesh(const SurfelMap& map) {
  const SurfelMapOptions& o = map.options();
  const int depth = o.server.mesh_depth;
  SurfelExportOptions select;
  select.depth = depth;
  select.min_points = std::max(1, o.association.min_points);
  select.min_planarity = o.association.planarity_threshold(depth);
  const std::vector<Surfel> surfels = select_surfels(map, select);
  MeshOptions mesh;
  mesh.max_edge = o.server.mesh_max_edge > 0 ? o.server.mesh_max_edge : 3 * voxel_edge(o.leaf_size, depth);
  return reconstruct_surface(surfels, mesh);
}

}  // namespace slict::mapping
