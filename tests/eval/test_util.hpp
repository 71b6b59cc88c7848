#pragma once
// Small builders shared by the evaluator tests.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "slict/interfaces/types.hpp"

namespace slict::eval::test {

inline Eigen::Quaterniond rz_deg(double deg) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()));
}

inline StampedPose at(double t_s, const Eigen::Vector3d& p, const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
  return {Time::from_ns(std::llround(t_s * 1e9)), Pose(q, p)};
}

/// A smooth 3-D curve sampled at 10 Hz with turning heading: non-degenerate for alignment.
inline std::vector<StampedPose> curve(size_t n, double t0_s = 100.0) {
  std::vector<StampedPose> out;
  for (size_t i = 0; i < n; ++i) {
    const double s = 0.1 * static_cast<double>(i);
    const Eigen::Vector3d p(10 * std::sin(0.3 * s), 6 * std::cos(0.2 * s) + s, 0.5 * std::sin(0.7 * s));
    const Eigen::Quaterniond q = Eigen::AngleAxisd(0.3 * s, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(0.1 * std::sin(s), Eigen::Vector3d::UnitX());
    out.push_back(at(t0_s + s, p, q));
  }
  return out;
}

inline std::vector<Pose> poses_of(const std::vector<StampedPose>& v) {
  std::vector<Pose> out;
  for (const auto& sp : v) out.push_back(sp.pose);
  return out;
}

inline std::string tmp_path(const std::string& name) { return std::string(SLICT_TEST_TMP_DIR) + "/eval_" + name; }

}  // namespace slict::eval::test
