#include "slict/eval/alignment.hpp"

#include <string>

#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace slict::eval {
namespace {

constexpr double kRelativeRankTolerance = 1e-10;

Status check_inputs(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& y) {
  if (x.size() != y.size()) {
    return make_error(ErrorCode::kInvalidArgument, "umeyama: " + std::to_string(x.size()) + " estimate points but " +
                                                       std::to_string(y.size()) + " reference points");
  }
  if (x.empty()) return make_error(ErrorCode::kInvalidArgument, "umeyama: no points to align");
  for (size_t i = 0; i < x.size(); ++i) {
    if (!x[i].allFinite() || !y[i].allFinite()) {
      return make_error(ErrorCode::kInvalidArgument, "umeyama: point pair " + std::to_string(i) + " is not finite");
    }
  }
  return ok_status();
}

Eigen::Vector3d mean_of(const std::vector<Eigen::Vector3d>& v) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : v) sum += p;
  return sum / static_cast<double>(v.size());
}

/// For collinear (rank-1) or coincident points every rotation about the line fits equally well; take
/// the smallest one that turns the estimate's line direction onto the reference's (identity when the
/// points coincide), so that identical inputs give R = I.
Eigen::Matrix3d smallest_rotation(const Eigen::JacobiSVD<Eigen::Matrix3d>& svd, bool has_direction) {
  if (!has_direction) return Eigen::Matrix3d::Identity();
  // Sigma_xy = d0 u0 v0^T: the estimate direction v0 maps onto the reference direction u0.
  const Eigen::Vector3d v0 = svd.matrixV().col(0);
  const Eigen::Vector3d u0 = svd.matrixU().col(0);
  return Eigen::Quaterniond::FromTwoVectors(v0, u0).toRotationMatrix();
}

}  // namespace

Result<AlignmentResult> umeyama(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& y,
                                bool with_scale) {
  SLICT_RETURN_IF_ERROR(check_inputs(x, y));
  const double n = static_cast<double>(x.size());
  const Eigen::Vector3d mu_x = mean_of(x);  // eq. (34)
  const Eigen::Vector3d mu_y = mean_of(y);  // eq. (35)
  double sigma_x2 = 0;                      // eq. (36)
  Eigen::Matrix3d Sigma_xy = Eigen::Matrix3d::Zero();  // eq. (38)
  for (size_t i = 0; i < x.size(); ++i) {
    const Eigen::Vector3d dx = x[i] - mu_x;
    sigma_x2 += dx.squaredNorm() / n;
    Sigma_xy += (y[i] - mu_y) * dx.transpose() / n;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Sigma_xy, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();  // eq. (39)/(43): reflection guard
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;

  AlignmentResult result;
  result.S_ref_est.R = svd.matrixU() * S * svd.matrixV().transpose();  // eq. (40)
  const bool rank_below_2 = d(1) <= kRelativeRankTolerance * d(0) || !(d(0) > 0);
  result.rotation_ambiguous = x.size() < 3 || rank_below_2;
  if (rank_below_2) result.S_ref_est.R = smallest_rotation(svd, d(0) > 0);
  if (with_scale) {
    if (!(sigma_x2 > 0)) {
      return make_error(ErrorCode::kFailed, "umeyama: estimate points have no spread, scale is undefined");
    }
    result.S_ref_est.scale = (d.asDiagonal() * S).trace() / sigma_x2;  // eq. (42)
  }
  result.S_ref_est.t = mu_y - result.S_ref_est.scale * (result.S_ref_est.R * mu_x);  // eq. (41)
  return result;
}

}  // namespace slict::eval
