#pragma once
// BALM's keyframe poses (shared/data/README.md, balm_head): alidarPose.csv holds 4 text lines per pose,
// each 4 comma-separated numbers with a trailing comma: the 3 rows of [R | t] of T_world_lidar
// (p_world = R p + t), then "0,0,0,<time>" with the keyframe time in Unix seconds. Pose k belongs to
// full<k>.pcd.
#include <string>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"

namespace slict::io {

/// Errors name the file and line (a line that is not 4 numbers, a 4th line that is not 0,0,0,t, a
/// rotation block that is not a rotation, a line count that is not a multiple of 4).
Result<std::vector<StampedPose>> read_balm_poses(const std::string& path);

}  // namespace slict::io
