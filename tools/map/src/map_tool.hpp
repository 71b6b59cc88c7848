#pragma once
// slict_map: builds a surfel map from scans with known poses, prints its statistics and writes the
// exports. The pieces behind the thin main (slict_map_main.cpp).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "slict/interfaces/options_yaml.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/mapping/surfel_map_options.hpp"

namespace slict::map_tool {

struct Request {
  std::string kitti;               // KITTI raw folder (with `trajectory`)
  std::string pcd_dir;             // folder of PCD/PLY scans (with `trajectory`)
  std::string trajectory;          // T_world_scan per scan: KITTI 3x4, TUM, or BALM alidarPose.csv
  std::string config;              // slict configuration file; its `map` group is used
  std::vector<OptionOverride> overrides;
  size_t first = 0;                // scans [first, first + count)
  size_t count = 0;                // 0: all
  std::string out;                 // output prefix ("" = no files)
  std::string format = "ply";      // ply or pcd
  int vdb_depth = 2;
  int query_scan = -1;             // report the association of this scan (its index) against the map
};

/// One scan with its pose in the map frame.
struct PosedScan {
  std::string name;
  Pose T_world_scan;
  std::shared_ptr<PointCloud> cloud;
};

/// Poses by file type: *.csv is BALM, otherwise a TUM or KITTI trajectory (detected).
Result<std::vector<Pose>> read_poses(const std::string& path);

/// Scans [first, first + count) of the input named by the request, with their poses.
Result<std::vector<PosedScan>> load_scans(const Request& request);

/// The map options: defaults, the configuration file's `map` group, then the overrides (map.<key>=...).
Result<mapping::SurfelMapOptions> map_options(const Request& request);

/// Builds, reports on stdout, writes the exports.
Status run(const Request& request);

}  // namespace slict::map_tool
