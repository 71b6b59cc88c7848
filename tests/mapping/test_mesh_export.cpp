// The surface mesh export (mesh_ply.hpp, surface_mesh.hpp): a valid binary PLY, read back here byte by byte,
// whose vertices are surfel means of the map and whose triangles are short and lie on the surfaces.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "map_test_util.hpp"
#include "slict/mapping/map_export.hpp"
#include "slict/mapping/mesh_ply.hpp"

namespace slict::mapping::test {
namespace {

/// A corner of a room: floor z = 0, walls x = 0 and y = 0, each 6 m x 3 m or 6 m x 6 m, 1 cm noise.
SurfelMap room() {
  SurfelMapOptions o;
  o.leaf_size = 0.1;
  o.depth_max = 4;
  o.association.depth_max = 4;
  o.server.mesh_depth = 1;  // 0.2 m voxels
  auto map = SurfelMap::create(o);
  EXPECT_TRUE(map.ok());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.05, 5.95), h(0.05, 2.95);
  std::normal_distribution<double> g(0.0, 0.01);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 60000; ++i) {
    pts.emplace_back(u(rng), u(rng), g(rng));
    pts.emplace_back(g(rng), u(rng), h(rng));
    pts.emplace_back(u(rng), g(rng), h(rng));
  }
  Pose T;
  T.p = Eigen::Vector3d(0.013, 0.021, 0.007);  // off the voxel grid
  EXPECT_TRUE(map->insert_keyframe(keyframe(1, T, cloud_of(pts))).ok());
  return std::move(*map);
}

struct Ply {
  std::vector<Eigen::Vector3f> vertices, normals;
  std::vector<std::array<int32_t, 3>> faces;
};

/// Reads the PLY the writer documents, checking its header line by line.
Ply read_mesh_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  std::string line;
  std::vector<std::string> header;
  while (std::getline(in, line) && line != "end_header") header.push_back(line);
  EXPECT_EQ(line, "end_header");
  EXPECT_GE(header.size(), 12u);
  EXPECT_EQ(header[0], "ply");
  EXPECT_EQ(header[1], "format binary_little_endian 1.0");
  size_t nv = 0, nf = 0;
  std::vector<std::string> props;
  for (const std::string& l : header) {
    std::istringstream s(l);
    std::string a, b;
    s >> a >> b;
    if (a == "element" && b == "vertex") s >> nv;
    if (a == "element" && b == "face") s >> nf;
    if (a == "property") props.push_back(l);
  }
  const std::vector<std::string> want{"property float x",  "property float y",  "property float z",
                                      "property float nx", "property float ny", "property float nz",
                                      "property list uchar int vertex_indices"};
  EXPECT_EQ(props, want);
  Ply p;
  for (size_t i = 0; i < nv; ++i) {
    float v[6];
    in.read(reinterpret_cast<char*>(v), sizeof(v));
    p.vertices.emplace_back(v[0], v[1], v[2]);
    p.normals.emplace_back(v[3], v[4], v[5]);
  }
  for (size_t i = 0; i < nf; ++i) {
    uint8_t n = 0;
    in.read(reinterpret_cast<char*>(&n), 1);
    EXPECT_EQ(n, 3) << "face " << i;
    std::array<int32_t, 3> f{};
    in.read(reinterpret_cast<char*>(f.data()), 12);
    p.faces.push_back(f);
  }
  EXPECT_TRUE(in) << "the file ends early";
  in.peek();
  EXPECT_TRUE(in.eof()) << "bytes after the last face";
  return p;
}

TEST(MeshExport, AValidPlyWhoseVerticesAreSurfelMeansAndWhoseTrianglesLieOnTheWalls) {
  const SurfelMap map = room();
  const std::filesystem::path dir = std::filesystem::path(SLICT_TEST_TMP_DIR) / "mesh_export";
  std::filesystem::remove_all(dir);
  auto set = parse_map_export_set("mesh");
  ASSERT_TRUE(set.ok());
  auto written = write_map_exports(map, dir.string(), *set);
  ASSERT_TRUE(written.ok()) << written.error().message;
  ASSERT_EQ(written->size(), 1u);
  EXPECT_EQ(std::filesystem::path(written->front()).filename(), "map_mesh.ply");
  const Ply ply = read_mesh_ply(written->front());

  // Surfel means at the mesh depth, by voxel.
  const int depth = map.options().server.mesh_depth;
  std::vector<Surfel> surfels;
  map.for_each_node([&](const NodeView& v) {
    if (v.key.depth == depth) surfels.push_back(v.surfel());
  });
  // Three planes of 6 x 6, 6 x 3 and 6 x 3 m in 0.2 m voxels: 1800 voxels; most are meshed.
  EXPECT_GT(ply.vertices.size(), 1200u);
  EXPECT_GT(ply.faces.size(), 1500u);
  double worst_vertex = 0;
  for (size_t i = 0; i < ply.vertices.size(); ++i) {
    double nearest = 1e9;
    for (const Surfel& s : surfels) nearest = std::min(nearest, (s.mean - ply.vertices[i].cast<double>()).norm());
    worst_vertex = std::max(worst_vertex, nearest);
  }
  EXPECT_LT(worst_vertex, 1e-5);  // float rounding of a mean

  const double max_edge = 3 * voxel_edge(map.options().leaf_size, depth);
  for (size_t f = 0; f < ply.faces.size(); ++f) {
    std::array<Eigen::Vector3d, 3> v;
    for (int k = 0; k < 3; ++k) {
      const int32_t idx = ply.faces[f][static_cast<size_t>(k)];
      ASSERT_GE(idx, 0);
      ASSERT_LT(static_cast<size_t>(idx), ply.vertices.size());
      v[static_cast<size_t>(k)] = ply.vertices[static_cast<size_t>(idx)].cast<double>();
    }
    ASSERT_FALSE(ply.faces[f][0] == ply.faces[f][1] || ply.faces[f][1] == ply.faces[f][2] || ply.faces[f][0] == ply.faces[f][2]);
    for (int k = 0; k < 3; ++k) EXPECT_LE((v[static_cast<size_t>(k)] - v[static_cast<size_t>((k + 1) % 3)]).norm(), max_edge + 1e-5);
    // Every triangle lies on one of the three planes, apart from those that turn the two corners: the
    // centroid is within 5 cm of a plane.
    const Eigen::Vector3d c = (v[0] + v[1] + v[2]) / 3;
    EXPECT_LT(std::min({std::abs(c.x() - 0.013), std::abs(c.y() - 0.021), std::abs(c.z() - 0.007)}), 0.3) << f;
  }
  size_t on_plane = 0;
  for (const auto& face : ply.faces) {
    const Eigen::Vector3d c = (ply.vertices[static_cast<size_t>(face[0])] + ply.vertices[static_cast<size_t>(face[1])] +
                               ply.vertices[static_cast<size_t>(face[2])]).cast<double>() / 3;
    if (std::min({std::abs(c.x() - 0.013), std::abs(c.y() - 0.021), std::abs(c.z() - 0.007)}) < 0.05) ++on_plane;
  }
  EXPECT_GT(static_cast<double>(on_plane), 0.95 * static_cast<double>(ply.faces.size()));
}

TEST(MeshExport, BadInputIsNamed) {
  std::vector<Surfel> s(5);
  s[3].mean.x() = std::nan("");
  auto m = reconstruct_surface(s, MeshOptions{});
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("surfel 3 is not finite"), std::string::npos) << m.error().message;
  MeshOptions o;
  o.max_edge = 0;
  m = reconstruct_surface({}, o);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("max_edge"), std::string::npos);
  TriangleMesh bad;
  bad.vertices.resize(2);
  bad.normals.resize(2);
  bad.faces.push_back({0, 1, 2});
  const Status w = write_mesh_ply(bad, (std::filesystem::path(SLICT_TEST_TMP_DIR) / "bad_mesh.ply").string());
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.error().message.find("face 0 names vertex 2 of 2"), std::string::npos) << w.error().message;
  auto set = parse_map_export_set("mesh,stl");
  ASSERT_FALSE(set.ok());
  EXPECT_NE(set.error().message.find("'stl'"), std::string::npos);
}

}  // namespace
}  // namespace slict::mapping::test
