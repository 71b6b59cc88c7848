#pragma once
// Minimal readers for the two known files of ../shared/data/registration (binary little-endian PLY with
// x y z scalar_intensity, binary PCD v0.7 with x y z intensity, all float32), and the reference 4x4
// matrices. Only for this test: the project's PCD/PLY reader lives in tools/io.
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>

#include <Eigen/Core>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/loop/cloud_ops.hpp"

namespace slict::loop::test {

/// Reads the header up to `end_marker` (a full line), returning the count after `count_key`.
inline Result<Points> read_xyzi_float_file(const std::string& path, const std::string& count_key,
                                           const std::string& end_marker) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kIo, path + ": cannot open");
  std::string line;
  long long count = -1;
  while (std::getline(in, line)) {
    if (line.rfind(count_key, 0) == 0) count = std::stoll(line.substr(count_key.size()));
    if (line == end_marker) break;
  }
  if (count <= 0) return make_error(ErrorCode::kCorrupt, path + ": no '" + count_key + "' in the header");
  Points out;
  out.reserve(static_cast<size_t>(count));
  for (long long i = 0; i < count; ++i) {
    float v[4];
    if (!in.read(reinterpret_cast<char*>(v), sizeof(v))) {
      return make_error(ErrorCode::kTruncated, path + ": ends at point " + std::to_string(i));
    }
    out.emplace_back(double(v[0]), double(v[1]), double(v[2]));
  }
  return out;
}

inline Result<Points> read_ply_xyzi(const std::string& path) {
  return read_xyzi_float_file(path, "element vertex ", "end_header");
}
inline Result<Points> read_pcd_xyzi(const std::string& path) {
  return read_xyzi_float_file(path, "POINTS ", "DATA binary");
}

inline Result<Pose> read_matrix4(const std::string& path) {
  std::ifstream in(path);
  Eigen::Matrix4d T;
  for (int i = 0; i < 16; ++i) {
    if (!(in >> T(i / 4, i % 4))) return make_error(ErrorCode::kCorrupt, path + ": fewer than 16 numbers");
  }
  return Pose::from_matrix(T);
}

}  // namespace slict::loop::test
