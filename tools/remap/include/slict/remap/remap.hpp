#pragma once
// Offline re-mapping (slict_remap): rebuild the surfel map from a keyframe store with corrected (or any
// other) poses and write the exports.
#include <cstddef>
#include <string>

#include "slict/interfaces/status.hpp"
#include "slict/mapping/surfel_map_options.hpp"

namespace slict::remap {

struct RemapRequest {
  std::string keyframes;  // the keyframe store file (slict/mapping/keyframe_store.hpp)
  std::string poses;      // TUM (matched to keyframes by stamp) or KITTI (one pose per keyframe, in order)
  std::string out;        // output folder, created when absent
  mapping::SurfelMapOptions map;
  int vdb_depth = 2;      // depth of the OpenVDB export (voxel 2^depth leaf_size)
};

struct RemapSummary {
  size_t keyframes = 0;   // keyframes in the map
  size_t moved = 0;       // keyframes whose pose differs from the stored one
  size_t points = 0;      // points in the map
  size_t surfels = 0;     // nodes with N >= the association's min_points (the rows of surfels.ply)
};

/// Inserts every stored keyframe at its stored pose, moves those whose new pose differs (SurfelMap::move_keyframe,
/// as a loop correction would), and writes to `out`:
///   poses.tum      the keyframe poses used (TUM, T_world_body)
///   points.ply     the map's points (slict/mapping/map_export.hpp: write_map_points)
///   surfels.ply    every node with N >= min_points (write_surfels)
///   map.vdb        the nodes at vdb_depth (write_vdb)
///   map.slictmap   the native map file (slict/mapping/map_file.hpp), loadable by load_map
/// The keyframes come in the store's order (robot, then id). A pose that matches no keyframe is ignored; a
/// keyframe without a pose, or a damaged store (any problem read_keyframe_store() lists), is an error naming it.
Result<RemapSummary> remap(const RemapRequest& request);

}  // namespace slict::remap
