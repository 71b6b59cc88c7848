#pragma once
// Offline re-mapping (slict_remap): rebuild the surfel map from a keyframe store with corrected (or any
// other) poses and write the exports.
#include <cstddef>
#include <string>

#include "slict/interfaces/status.hpp"
#include "slict/mapping/surfel_map_options.hpp"

namespace slict::remap {

struct RemapRequest {
  std::string keyframes;  // the keyframe store (slict/io/keyframe_store.hpp)
  std::string poses;      // TUM (matched to keyframes by stamp) or KITTI (one pose per keyframe, in order)
  std::string out;        // output folder, created when absent
  mapping::SurfelMapOptions map;
};

struct RemapSummary {
  size_t keyframes = 0;   // keyframes in the map
  size_t moved = 0;       // keyframes whose pose differs from the stored one
  size_t points = 0;      // points in the map
  size_t surfels = 0;     // planar nodes written to surfels.ply
};

/// Inserts every stored keyframe at its stored pose, moves those whose new pose differs (through
/// MapCorrectionSink, as a loop correction would), and writes to `out`:
///   poses.tum    the keyframe poses used (TUM, T_world_body)
///   points.ply   every keyframe point in the world frame (binary PLY: x y z intensity, float32)
///   surfels.ply  every planar node (binary PLY: x y z nx ny nz planarity float32, depth count int32)
/// A pose that matches no keyframe is ignored; a keyframe without a pose, a missing cloud or a cut-short
/// index is an error naming it.
Result<RemapSummary> remap(const RemapRequest& request);

}  // namespace slict::remap
