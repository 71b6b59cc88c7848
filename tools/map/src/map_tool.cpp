#include "map_tool.hpp"

#include <chrono>
#include <cstdio>

#include "slict/app/system_options.hpp"
#include "slict/mapping/map_export.hpp"
#include "slict/mapping/map_file.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace slict::map_tool {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void print_stats(const mapping::MapStats& s, double leaf_size, double insert_s) {
  std::printf("points %llu in %zu keyframes, inserted in %.3f s (%.2f M points/s)\n",
              static_cast<unsigned long long>(s.points), s.keyframes, insert_s,
              insert_s > 0 ? static_cast<double>(s.points) / insert_s * 1e-6 : 0.0);
  std::printf("depth  voxel (m)      nodes     planar\n");
  size_t nodes = 0;
  for (const auto& l : s.levels) {
    nodes += l.nodes;
    std::printf("%5d  %9.3f  %9zu  %9zu\n", l.depth, mapping::voxel_edge(leaf_size, l.depth), l.nodes, l.planar);
  }
  std::printf("nodes %zu; memory: nodes %.1f MB (%.1f B per point), keyframe clouds %.1f MB\n", nodes,
              static_cast<double>(s.node_bytes) * 1e-6,
              s.points ? static_cast<double>(s.node_bytes) / static_cast<double>(s.points) : 0.0,
              static_cast<double>(s.keyframe_bytes) * 1e-6);
}

void report_query(const mapping::SurfelMap& map, const PosedScan& scan) {
  std::vector<Eigen::Vector3d> f;
  std::vector<double> range;
  for (const Point& p : scan.cloud->points) {
    if (!p.xyz().allFinite()) continue;
    f.push_back(scan.T_world_scan * p.xyz_d());
    range.push_back(p.xyz_d().norm());
  }
  mapping::AssociationOptions o = map.options().association;
  o.keep = mapping::AssociationKeep::kFinest;
  mapping::AssociationBatch batch;
  const auto t0 = Clock::now();
  map.associate_batch(f, range, o, batch);
  const double t = seconds_since(t0);
  std::printf("association of %s (%zu points, finest depth kept): %.1f %% associated, %.2f us per point\n",
              scan.name.c_str(), f.size(), f.empty() ? 0.0 : 100.0 * double(batch.associated_points()) / double(f.size()),
              f.empty() ? 0.0 : t / double(f.size()) * 1e6);
}

Status write_outputs(const mapping::SurfelMap& map, const Request& r) {
  const std::string ext = "." + r.format;
  const std::string points = r.out + "_points" + ext, surfels = r.out + "_surfels" + ext;
  const std::string vdb = r.out + ".vdb", native = r.out + ".slictmap";
  SLICT_RETURN_IF_ERROR(mapping::write_map_points(map, points));
  mapping::SurfelExportOptions so;
  so.min_points = map.options().association.min_points;
  SLICT_RETURN_IF_ERROR(mapping::write_surfels(map, surfels, so));
  SLICT_RETURN_IF_ERROR(mapping::write_vdb(map, vdb, r.vdb_depth));
  SLICT_RETURN_IF_ERROR(mapping::save_map(map, native));
  std::printf("wrote %s, %s (nodes with N >= %d), %s (depth %d), %s\n", points.c_str(), surfels.c_str(), so.min_points,
              vdb.c_str(), r.vdb_depth, native.c_str());
  return ok_status();
}

}  // namespace

Result<mapping::SurfelMapOptions> map_options(const Request& r) {
  app::SystemOptions system;
  if (r.config.empty()) {
    SLICT_RETURN_IF_ERROR(load_options_from_string("{}", system, "defaults", r.overrides));
  } else {
    SLICT_RETURN_IF_ERROR(load_options_from_file(r.config, system, r.overrides));
  }
  return system.map;
}

Status run(const Request& r) {
  if (r.format != "ply" && r.format != "pcd") {
    return make_error(ErrorCode::kInvalidArgument, "--format must be ply or pcd, got '" + r.format + "'");
  }
  SLICT_ASSIGN_OR_RETURN(const mapping::SurfelMapOptions options, map_options(r));
  SLICT_ASSIGN_OR_RETURN(mapping::SurfelMap map, mapping::SurfelMap::create(options));
  const auto t_load = Clock::now();
  SLICT_ASSIGN_OR_RETURN(const std::vector<PosedScan> scans, load_scans(r));
  std::printf("read %zu scans in %.2f s; leaf %.3f m, depths %d..%d\n", scans.size(), seconds_since(t_load),
              options.leaf_size, options.depth_min(), options.depth_max);
  double insert_s = 0;
  for (size_t i = 0; i < scans.size(); ++i) {
    Keyframe kf;
    kf.id = r.first + i;
    kf.stamp = scans[i].cloud->stamp;
    kf.T_world_body = scans[i].T_world_scan;
    kf.cloud_body = scans[i].cloud;
    const auto t0 = Clock::now();
    if (Status s = map.insert_keyframe(kf); !s) return s.error().wrap(scans[i].name);
    insert_s += seconds_since(t0);
  }
  print_stats(map.stats(), options.leaf_size, insert_s);
  if (r.query_scan >= 0) {
    const auto q = static_cast<size_t>(r.query_scan);
    if (q < r.first || q >= r.first + scans.size()) {
      return make_error(ErrorCode::kInvalidArgument, "--query-scan " + std::to_string(q) + " is not a loaded scan");
    }
    report_query(map, scans[q - r.first]);
  }
  if (!r.out.empty()) SLICT_RETURN_IF_ERROR(write_outputs(map, r));
  return ok_status();
}

}  // namespace slict::map_tool
