#pragma once
// The native map file (slict_mapping_io): every node's moments and every keyframe (pose and cloud), so
// that a map survives a restart exactly -- the loaded map answers every query as the saved one did and
// its keyframes can still be moved and removed.
//
// Layout, little-endian, no padding:
//   "SLICTMAP", u32 version (1), f64 leaf_size, i32 depth_max, u8 keep_leaves,
//   u64 node count, per node: i32 depth, i64 x, y, z, f64 N, f64 S[3], f64 C[6] (xx xy xz yy yz zz),
//   u64 keyframe count, per keyframe: u64 id, i64 stamp ns, f64 qx qy qz qw, f64 px py pz,
//     i64 cloud stamp ns, u32 frame_id length + bytes, u64 point count,
//     per point: f32 x y z intensity, i32 dt_ns, u16 ring, u8 lidar_id,
//   u32 CRC-32 (zlib) of everything before it.
#include <string>

#include "slict/interfaces/status.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace slict::mapping {

Status save_map(const SurfelMap& map, const std::string& path);

/// Checks the magic, version, sizes and CRC (errors name the byte offset), then the snapshot's
/// consistency (SurfelMap::from_snapshot). The association options are not stored: they are the caller's.
Result<SurfelMap> load_map(const std::string& path, const AssociationOptions& association = {});

}  // namespace slict::mapping
