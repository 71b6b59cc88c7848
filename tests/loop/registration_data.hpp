#pragma once
// The reference 4x4 matrices of ../shared/data/registration (the clouds are read by slict/mapping/pcd_ply.hpp).
#include <fstream>
#include <string>

#include <Eigen/Core>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/status.hpp"

namespace slict::loop::test {

inline Result<Pose> read_matrix4(const std::string& path) {
  std::ifstream in(path);
  Eigen::Matrix4d T;
  for (int i = 0; i < 16; ++i) {
    if (!(in >> T(i / 4, i % 4))) return make_error(ErrorCode::kCorrupt, path + ": fewer than 16 numbers");
  }
  return Pose::from_matrix(T);
}

}  // namespace slict::loop::test
