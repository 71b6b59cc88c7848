#pragma once
// Trajectory files: TUM (`t x y z qx qy qz qw`, seconds) and KITTI (12 numbers of a row-major 3x4
// [R|t] per line, no time; times come from a separate list when needed).
#include <string>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"

namespace slict::io {

enum class TrajectoryFormat { kTum, kKitti };

/// Reads a trajectory. '#' comment lines and blank lines are skipped; any other malformed line is an
/// error naming the file and line. KITTI poses get stamps 0, 1, 2, ... ns unless `kitti_times` is given.
Result<std::vector<StampedPose>> read_trajectory(const std::string& path, TrajectoryFormat format,
                                                 const std::vector<Time>* kitti_times = nullptr);
Status write_trajectory(const std::string& path, const std::vector<StampedPose>& poses, TrajectoryFormat format);
/// "tum" -> kTum, "kitti" -> kKitti; otherwise an error naming the text.
Result<TrajectoryFormat> parse_trajectory_format(const std::string& name);
/// Guesses from the first data line: 8 numbers TUM, 12 numbers KITTI.
Result<TrajectoryFormat> detect_trajectory_format(const std::string& path);

}  // namespace slict::io
