#pragma once
// Trajectory files: TUM (`t x y z qx qy qz qw`, seconds) and KITTI (12 numbers of a row-major 3x4
// [R|t] per line, no time; times come from a separate list when needed).
//
// Reading: fields are separated by spaces or tabs; non-finite numbers are rejected; a TUM quaternion
// is normalised (a norm below 1e-6 is an error); a KITTI rotation block must be a rotation to within
// 1e-3 (||R^T R - I||, det > 0) and is projected onto SO(3). Time stamps are parsed from their decimal
// text exactly (no double in between), so nanosecond stamps survive a round trip.
// Writing: TUM stamps as integer seconds and nine decimals taken from the integer ns; every other
// number as the shortest text that reads back to the same double.
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"

namespace slict {

enum class TrajectoryFormat { kTum, kKitti };

/// Reads a trajectory. '#' comment lines and blank lines are skipped; any other malformed line is an
/// error naming the file and line. KITTI poses get stamps 0, 1, 2, ... ns unless `kitti_times` is given
/// (then it must hold exactly one time per pose).
Result<std::vector<StampedPose>> read_trajectory(const std::string& path, TrajectoryFormat format,
                                                 const std::vector<Time>* kitti_times = nullptr);
/// The same from text in memory; `source_name` stands for the file name in error messages.
Result<std::vector<StampedPose>> parse_trajectory(std::string_view text, TrajectoryFormat format,
                                                  const std::string& source_name,
                                                  const std::vector<Time>* kitti_times = nullptr);
Status write_trajectory(const std::string& path, const std::vector<StampedPose>& poses, TrajectoryFormat format);
/// The text write_trajectory puts in a file; an error names the first non-finite pose.
Result<std::string> format_trajectory(const std::vector<StampedPose>& poses, TrajectoryFormat format);
/// A trajectory file written as the poses come: each one appended (the text write_trajectory writes) and
/// flushed to the file, so a process that is killed leaves every pose before its last append.
class TrajectoryStream {
 public:
  /// Creates (or empties) the file.
  static Result<TrajectoryStream> open(const std::string& path, TrajectoryFormat format);
  /// Appends one pose; an error (nothing written) for a non-finite pose or a failed write, naming the file.
  Status append(const StampedPose& pose);
  size_t written() const { return written_; }
  const std::string& path() const { return path_; }

 private:
  struct Close {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Close> file_;
  std::string path_;
  TrajectoryFormat format_ = TrajectoryFormat::kTum;
  size_t written_ = 0;
};

/// "tum" -> kTum, "kitti" -> kKitti; otherwise an error naming the text.
Result<TrajectoryFormat> parse_trajectory_format(const std::string& name);
/// Guesses from the first data line: 8 numbers TUM, 12 numbers KITTI.
Result<TrajectoryFormat> detect_trajectory_format(const std::string& path);

/// A list of times, one per line, in seconds (KITTI odometry `times.txt`, "1.036e-01" allowed).
/// '#' comments and blank lines are skipped.
Result<std::vector<Time>> read_time_list(const std::string& path);
/// Exact decimal seconds -> ns: "1317042272.349659964", "-0.5", "1.5e-3"; digits beyond the
/// nanosecond are rounded half away from zero. Errors on anything else or on int64 overflow.
Result<Time> parse_time_seconds(std::string_view text);
/// "1317042272.349659964", "-0.500000000": integer seconds and nine decimals, exact.
std::string format_time_seconds(Time t);

}  // namespace slict
