#include "slict/mapping/map_export.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>

#include "slict/mapping/map_file.hpp"
#include "slict/mapping/mesh_ply.hpp"
#include "slict/mapping/pcd_ply.hpp"

namespace slict::mapping {

namespace {

PointField& column(PointTable& t, const char* name, ScalarType type, size_t reserve) {
  t.fields.push_back({name, type, {}});
  t.fields.back().values.reserve(reserve);
  return t.fields.back();
}

}  // namespace

Status write_map_points(const SurfelMap& map, const std::string& path, const PointExportOptions& options) {
  const ScalarType xyz = options.double_coordinates ? ScalarType::kFloat64 : ScalarType::kFloat32;
  const std::vector<uint64_t> ids = map.keyframe_ids();
  size_t n = 0;
  bool small_ids = true;
  for (uint64_t id : ids) {
    const Keyframe& kf = *map.find_keyframe(id);
    if (!kf.cloud_body) {
      return make_error(ErrorCode::kInvalidArgument, path + ": keyframe " + std::to_string(id) +
                                                         " has no cloud in memory (released): attach it first");
    }
    n += kf.cloud_body->size();
    small_ids = small_ids && id <= std::numeric_limits<uint32_t>::max();
  }
  PointTable t;
  t.fields.reserve(5);
  PointField& x = column(t, "x", xyz, n);
  PointField& y = column(t, "y", xyz, n);
  PointField& z = column(t, "z", xyz, n);
  PointField& intensity = column(t, "intensity", ScalarType::kFloat32, n);
  PointField* keyframe = small_ids ? &column(t, "keyframe", ScalarType::kUInt32, n) : nullptr;
  for (uint64_t id : ids) {
    const Keyframe& kf = *map.find_keyframe(id);
    const Eigen::Matrix3d R = kf.T_world_body.R();
    for (const Point& p : kf.cloud_body->points) {
      const Eigen::Vector3d w = R * p.xyz_d() + kf.T_world_body.p;
      x.values.push_back(w.x());
      y.values.push_back(w.y());
      z.values.push_back(w.z());
      intensity.values.push_back(static_cast<double>(p.intensity));
      if (keyframe) keyframe->values.push_back(static_cast<double>(id));
    }
  }
  return write_point_table(path, t);
}

std::vector<Surfel> select_surfels(const SurfelMap& map, const SurfelExportOptions& options) {
  std::vector<Surfel> out;
  map.for_each_node([&](const NodeView& v) {
    if (options.depth >= 0 && v.key.depth != options.depth) return;
    if (v.moments.n < options.min_points) return;
    Surfel s = v.surfel();
    if (s.planarity > options.min_planarity) out.push_back(s);  // false for an undefined (NaN) planarity
  });
  return out;
}

Status write_surfels(const SurfelMap& map, const std::string& path, const SurfelExportOptions& options) {
  const ScalarType xyz = options.double_coordinates ? ScalarType::kFloat64 : ScalarType::kFloat32;
  PointTable t;
  const char* names[] = {"x", "y", "z", "normal_x", "normal_y", "normal_z", "planarity", "lambda0", "lambda1", "lambda2"};
  for (size_t i = 0; i < 10; ++i) t.fields.push_back({names[i], i < 3 ? xyz : ScalarType::kFloat32, {}});
  t.fields.push_back({"depth", ScalarType::kUInt8, {}});
  t.fields.push_back({"count", ScalarType::kUInt32, {}});
  for (const Surfel& s : select_surfels(map, options)) {
    const double row[12] = {s.mean.x(),        s.mean.y(),        s.mean.z(),       s.normal.x(),
                            s.normal.y(),      s.normal.z(),      s.planarity,      s.eigenvalues[0],
                            s.eigenvalues[1],  s.eigenvalues[2],  double(s.depth),  double(s.count)};
    for (size_t i = 0; i < 12; ++i) t.fields[i].values.push_back(row[i]);
  }
  return write_point_table(path, t);
}

}  // namespace slict::mapping

namespace slict::mapping {

Result<MapExportSet> parse_map_export_set(const std::string& formats) {
  if (formats.empty()) return MapExportSet{};
  MapExportSet set{false, false, false, false, false};
  size_t start = 0;
  while (start <= formats.size()) {
    const size_t comma = std::min(formats.find(',', start), formats.size());
    const std::string name = formats.substr(start, comma - start);
    if (name == "ply_points") {
      set.points = true;
    } else if (name == "ply_surfels") {
      set.surfels = true;
    } else if (name == "vdb") {
      set.vdb = true;
    } else if (name == "native") {
      set.native = true;
    } else if (name == "mesh") {
      set.mesh = true;
    } else if (name == "all") {
      set = MapExportSet{true, true, true, true, true};
    } else {
      return make_error(ErrorCode::kInvalidArgument, "unknown map export format '" + name +
                                                         "' (known: vdb, ply_points, ply_surfels, native, mesh, all)");
    }
    start = comma + 1;
  }
  return set;
}

Result<std::vector<std::string>> write_map_exports(const SurfelMap& map, const std::string& dir,
                                                   const MapExportSet& set) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return make_error(ErrorCode::kIo, "cannot create export folder '" + dir + "': " + ec.message());
  const std::filesystem::path d(dir);
  std::vector<std::string> written;
  if (set.points) {
    written.push_back((d / "map_points.ply").string());
    SLICT_RETURN_IF_ERROR(write_map_points(map, written.back()));
  }
  if (set.surfels) {
    SurfelExportOptions surfels;
    surfels.min_points = map.options().association.min_points;
    written.push_back((d / "map_surfels.ply").string());
    SLICT_RETURN_IF_ERROR(write_surfels(map, written.back(), surfels));
  }
  if (set.vdb) {
    written.push_back((d / "map.vdb").string());
    SLICT_RETURN_IF_ERROR(write_vdb(map, written.back(), std::min(2, map.options().depth_max)));
  }
  if (set.native) {
    written.push_back((d / "map.slictmap").string());
    SLICT_RETURN_IF_ERROR(save_map(map, written.back()));
  }
  if (set.mesh) {
    SLICT_ASSIGN_OR_RETURN(const TriangleMesh mesh, map_surface_mesh(map));
    written.push_back((d / "map_mesh.ply").string());
    SLICT_RETURN_IF_ERROR(write_mesh_ply(mesh, written.back()));
  }
  return written;
}

}  // namespace slict::mapping
