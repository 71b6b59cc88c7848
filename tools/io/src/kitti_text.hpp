#pragma once
// Internal: the text files of a KITTI raw drive (timestamps, OXTS records, calibration).
#include <string>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/io/kitti_raw.hpp"

namespace slict::io {

/// "0000000042" + ext
std::string kitti_file_name(size_t index, const std::string& ext);
/// One timestamp per line; trailing blank lines allowed, other bad lines are errors "<file>:<line>: ...".
Result<std::vector<Time>> read_kitti_timestamps(const std::string& path);
/// One line of 30 numbers (stamp left at 0).
Result<OxtsRecord> read_oxts_file(const std::string& path);
/// "calib_time: ...", "R: 9 numbers", "T: 3 numbers" (T_velo_imu left at identity).
Result<KittiCalibration> read_kitti_calibration(const std::string& path);
/// The whole file, or an error naming it.
Result<std::string> read_text_file(const std::string& path);

}  // namespace slict::io
