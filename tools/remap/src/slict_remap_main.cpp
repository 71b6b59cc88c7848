// slict_remap --keyframes STORE --poses FILE --out DIR [--leaf-size M]: rebuild the surfel map from a
// keyframe store with corrected (or any other) poses and write the exports (see slict/remap/remap.hpp).
#include <cstdio>

#include "slict/cli/cli.hpp"
#include "slict/remap/remap.hpp"

int main(int argc, char** argv) {
  slict::remap::RemapRequest request;
  CLI::App app{"slict_remap: rebuild a map from stored keyframes", "slict_remap"};
  slict::cli::configure(app);
  app.add_option("--keyframes", request.keyframes, "a keyframe store (the SQLite file slict_offline and slict_map_server write)")
      ->required()
      ->type_name("FILE");
  app.add_option("--poses", request.poses,
                 "TUM poses (matched to keyframes by stamp) or KITTI poses (one per keyframe, in order)")
      ->required();
  app.add_option("--out", request.out, "receives poses.tum, points.ply, surfels.ply, map.vdb, map.slictmap")
      ->required()
      ->type_name("DIR");
  app.add_option("--leaf-size", request.map.leaf_size, "finest surfel leaf size in m")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--vdb-depth", request.vdb_depth, "octree depth of map.vdb")->check(CLI::Range(0, 12))->capture_default_str();
  if (const auto rc = slict::cli::parse(app, argc, argv)) return *rc;
  auto summary = slict::remap::remap(request);
  if (!summary.ok()) return slict::cli::fail("slict_remap", summary.error().to_string());
  std::printf("slict_remap: %zu keyframes (%zu moved), %zu points, %zu surfels -> %s\n", summary->keyframes,
              summary->moved, summary->points, summary->surfels, request.out.c_str());
  return slict::cli::kExitOk;
}
