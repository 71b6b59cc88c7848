// slict_remap --keyframes STORE --poses FILE --out DIR [--leaf-size M]: rebuild the surfel map from a
// keyframe store with corrected (or any other) poses and write the exports (see slict/remap/remap.hpp).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "slict/remap/remap.hpp"

namespace {

int usage(const char* why, int status = 2) {
  std::fprintf(status == 0 ? stdout : stderr,
               "slict_remap: %s\nusage: slict_remap --keyframes STORE --poses FILE --out DIR [--leaf-size M] [--vdb-depth D]\n"
               "  STORE  a keyframe store (index.txt + clouds/)\n"
               "  FILE   TUM poses (matched to keyframes by stamp) or KITTI poses (one per keyframe, in order)\n"
               "  DIR    receives poses.tum, points.ply, surfels.ply, map.vdb (depth D, default 2), map.slictmap\n",
               why);
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  slict::remap::RemapRequest request;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") return usage("rebuild a map from stored keyframes", 0);
    if (i + 1 >= argc) return usage(("missing value after " + arg).c_str());
    const std::string value = argv[++i];
    if (arg == "--keyframes") {
      request.keyframes = value;
    } else if (arg == "--poses") {
      request.poses = value;
    } else if (arg == "--out") {
      request.out = value;
    } else if (arg == "--leaf-size") {
      char* end = nullptr;
      request.map.leaf_size = std::strtod(value.c_str(), &end);
      if (end == value.c_str() || *end != '\0') return usage(("--leaf-size: not a number: " + value).c_str());
    } else if (arg == "--vdb-depth") {
      char* end = nullptr;
      const long depth = std::strtol(value.c_str(), &end, 10);
      if (end == value.c_str() || *end != '\0' || depth < 0 || depth > 12) {
        return usage(("--vdb-depth: not a depth in [0, 12]: " + value).c_str());
      }
      request.vdb_depth = static_cast<int>(depth);
    } else {
      return usage(("unknown argument " + arg).c_str());
    }
  }
  if (request.keyframes.empty() || request.poses.empty() || request.out.empty()) {
    return usage("--keyframes, --poses and --out are required");
  }
  auto summary = slict::remap::remap(request);
  if (!summary.ok()) {
    std::fprintf(stderr, "slict_remap: %s\n", summary.error().to_string().c_str());
    return 1;
  }
  std::printf("slict_remap: %zu keyframes (%zu moved), %zu points, %zu surfels -> %s\n", summary->keyframes,
              summary->moved, summary->points, summary->surfels, request.out.c_str());
  return 0;
}
