// slict_remap --keyframes STORE --poses FILE --out DIR [--leaf-size M]: rebuild the surfel map from a
// keyframe store with corrected (or any other) poses and write the exports (see slict/remap/remap.hpp).
// slict_remap --keyframes STORE --salvage NEW: copy what is intact of a damaged store into a new one
// (slict/mapping/keyframe_store.hpp, salvage_keyframe_store) and list what was lost.
#include <cstdio>

#include "slict/cli/cli.hpp"
#include "slict/mapping/keyframe_store.hpp"
#include "slict/remap/remap.hpp"

int main(int argc, char** argv) {
  slict::remap::RemapRequest request;
  CLI::App app{"slict_remap: rebuild a map from stored keyframes", "slict_remap"};
  slict::cli::configure(app);
  app.add_option("--keyframes", request.keyframes, "a keyframe store (the SQLite file slict_offline and slict_map_server write)")
      ->required()
      ->type_name("FILE");
  std::string salvage;
  auto* salvage_opt = app.add_option("--salvage", salvage,
                                     "copy the intact keyframes, corrections and meta values of a damaged --keyframes "
                                     "store into this new file, list what was lost, and stop")
                          ->type_name("FILE");
  auto* poses_opt = app.add_option("--poses", request.poses,
                                   "TUM poses (matched to keyframes by stamp) or KITTI poses (one per keyframe, in order)");
  auto* out_opt = app.add_option("--out", request.out, "receives poses.tum, points.ply, surfels.ply, map.vdb, map.slictmap")
                      ->type_name("DIR");
  salvage_opt->excludes(poses_opt)->excludes(out_opt);
  app.add_option("--leaf-size", request.map.leaf_size, "finest surfel leaf size in m")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--vdb-depth", request.vdb_depth, "octree depth of map.vdb")->check(CLI::Range(0, 12))->capture_default_str();
  if (const auto rc = slict::cli::parse(app, argc, argv)) return *rc;
  if (!salvage.empty()) {
    auto saved = slict::mapping::salvage_keyframe_store(request.keyframes, salvage);
    if (!saved.ok()) return slict::cli::fail("slict_remap", saved.error().to_string());
    for (const std::string& p : saved->problems) std::printf("slict_remap: lost: %s\n", p.c_str());
    std::printf("slict_remap: salvaged %zu keyframes, %zu corrections, %zu meta values -> %s (%zu problems)\n",
                saved->keyframes, saved->corrections, saved->meta, salvage.c_str(), saved->problems.size());
    return slict::cli::kExitOk;
  }
  if (request.poses.empty() || request.out.empty()) {
    std::fprintf(stderr, "slict_remap: give --poses FILE and --out DIR (or --salvage FILE)\n");
    return slict::cli::kExitUsage;  // a bad command line, as slict::cli::parse reports one
  }
  auto summary = slict::remap::remap(request);
  if (!summary.ok()) return slict::cli::fail("slict_remap", summary.error().to_string());
  std::printf("slict_remap: %zu keyframes (%zu moved), %zu points, %zu surfels -> %s\n", summary->keyframes,
              summary->moved, summary->points, summary->surfels, request.out.c_str());
  return slict::cli::kExitOk;
}
