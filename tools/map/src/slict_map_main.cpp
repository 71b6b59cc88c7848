// slict_map: a surfel map from scans with known poses; statistics and exports.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "map_tool.hpp"

namespace {

constexpr const char* kUsage =
    "usage: slict_map (--kitti DIR | --scans DIR) --trajectory FILE [--config FILE] [--set map.key=value ...]\n"
    "                 [--first N] [--count N] [--query-scan N] [--out PREFIX] [--format ply|pcd] [--vdb-depth D]\n"
    "  --kitti DIR       KITTI raw drive folder; scan i gets pose i\n"
    "  --scans DIR       folder of .pcd/.ply scans (natural order of the number in the name); scan k gets pose k\n"
    "  --trajectory FILE T_world_scan per scan: KITTI 3x4 or TUM (detected), or BALM alidarPose.csv\n"
    "  --config FILE     a slict configuration; its `map` group is used (see mapping/README.md)\n"
    "  --query-scan N    report the association of scan N against the map (finest depth kept)\n"
    "  --out PREFIX      writes PREFIX_points.EXT, PREFIX_surfels.EXT, PREFIX.vdb (depth D, default 2),\n"
    "                    PREFIX.slictmap (reloadable map)\n";

bool parse_size(const std::string& text, size_t& out) {
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 0) return false;
  out = static_cast<size_t>(v);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  slict::map_tool::Request req;
  const std::vector<std::string> args(argv + 1, argv + argc);
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool has_value = i + 1 < args.size();
    const std::string value = has_value ? args[i + 1] : "";
    size_t n = 0;
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (!has_value) {
      std::fprintf(stderr, "slict_map: unknown or incomplete argument '%s'\n%s", a.c_str(), kUsage);
      return 2;
    }
    ++i;
    if (a == "--kitti") {
      req.kitti = value;
    } else if (a == "--scans") {
      req.pcd_dir = value;
    } else if (a == "--trajectory") {
      req.trajectory = value;
    } else if (a == "--config") {
      req.config = value;
    } else if (a == "--set") {
      auto o = slict::OptionOverride::parse(value);
      if (!o.ok()) {
        std::fprintf(stderr, "slict_map: %s\n", o.error().message.c_str());
        return 2;
      }
      req.overrides.push_back(*o);
    } else if ((a == "--first" || a == "--count" || a == "--query-scan" || a == "--vdb-depth") && parse_size(value, n)) {
      if (a == "--first") req.first = n;
      if (a == "--count") req.count = n;
      if (a == "--query-scan") req.query_scan = static_cast<int>(n);
      if (a == "--vdb-depth") req.vdb_depth = static_cast<int>(n);
    } else if (a == "--out") {
      req.out = value;
    } else if (a == "--format") {
      req.format = value;
    } else {
      std::fprintf(stderr, "slict_map: unknown argument or bad value: %s %s\n%s", a.c_str(), value.c_str(), kUsage);
      return 2;
    }
  }
  if (const slict::Status s = slict::map_tool::run(req); !s) {
    std::fprintf(stderr, "slict_map: %s\n", s.error().to_string().c_str());
    return 1;
  }
  return 0;
}
