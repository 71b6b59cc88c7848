// slict_map: a surfel map from scans with known poses; statistics and exports.
#include <cstdio>

#include "map_tool.hpp"
#include "slict/cli/cli.hpp"

int main(int argc, char** argv) {
  slict::map_tool::Request req;
  CLI::App app{"slict_map: builds a surfel map from scans with known poses, prints its statistics and writes the exports",
               "slict_map"};
  slict::cli::configure(app);
  auto* kitti = app.add_option("--kitti", req.kitti, "KITTI raw drive folder; scan i gets pose i")->type_name("DIR");
  auto* scans = app.add_option("--scans", req.pcd_dir,
                               "folder of .pcd/.ply scans (natural order of the number in the name); scan k gets pose k")
                    ->type_name("DIR");
  kitti->excludes(scans);
  app.add_option("--trajectory", req.trajectory,
                 "T_world_scan per scan: KITTI 3x4 or TUM (detected), or BALM alidarPose.csv")
      ->required();
  app.add_option("--config", req.config, "a slict configuration; its `map` group is used (see mapping/README.md)")
      ->check(CLI::ExistingFile);
  slict::cli::add_set(app, req.overrides, "override a map key: --set map.leaf_size=0.4 (repeatable)");
  app.add_option("--first", req.first, "first scan used");
  app.add_option("--count", req.count, "scans used (0: all)");
  app.add_option("--query-scan", req.query_scan, "report the association of scan N against the map (finest depth kept)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--out", req.out,
                 "writes PREFIX_points.EXT, PREFIX_surfels.EXT, PREFIX.vdb (depth --vdb-depth), PREFIX.slictmap "
                 "(reloadable map)")
      ->type_name("PREFIX");
  app.add_option("--format", req.format, "points and surfels as ply or pcd")->check(CLI::IsMember({"ply", "pcd"}));
  app.add_option("--vdb-depth", req.vdb_depth, "octree depth of the OpenVDB export")->check(CLI::Range(0, 12));
  if (const auto rc = slict::cli::parse(app, argc, argv)) return *rc;
  if (req.kitti.empty() && req.pcd_dir.empty()) {
    std::fprintf(stderr, "slict_map: one of --kitti or --scans is required\n(see slict_map --help)\n");
    return slict::cli::kExitUsage;
  }
  if (const slict::Status s = slict::map_tool::run(req); !s) return slict::cli::fail("slict_map", s.error().to_string());
  return slict::cli::kExitOk;
}
