#pragma once
// Umeyama alignment (S. Umeyama, "Least-squares estimation of transformation parameters between two
// point patterns", PAMI 1991): the similarity S = (s, R, t) minimising sum_i |y_i - (s R x_i + t)|^2.
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/status.hpp"

namespace slict::eval {

/// p_ref = scale * R * p_est + t. Applied to a pose T_world_body: R_ref = R R_est, p_ref = s R p_est + t.
struct Similarity {
  double scale = 1.0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return scale * (R * p) + t; }
  Pose apply(const Pose& T) const { return Pose(Eigen::Matrix3d(R * T.R()), apply(T.p)); }
};

struct AlignmentResult {
  Similarity S_ref_est;
  /// True when the points do not fix the rotation (fewer than 3 points, or all on one line): the
  /// returned rotation is one of several equally good ones.
  bool rotation_ambiguous = false;
};

/// Umeyama eqs. (34)-(43). x = estimate points, y = reference points, same size >= 1. With
/// `with_scale` false, s = 1 (SE(3)). Errors: size mismatch, no points, non-finite input, or a
/// scale request on points with no spread.
Result<AlignmentResult> umeyama(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& y,
                                bool with_scale);

}  // namespace slict::eval
