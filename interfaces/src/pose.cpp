#include "slict/interfaces/pose.hpp"

#include <Eigen/SVD>

namespace slict {

Pose Pose::from_matrix(const Eigen::Matrix4d& T) {
  // Nearest rotation (polar decomposition) so that published 7-digit matrices are accepted.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(T.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1.0;
    R = U * svd.matrixV().transpose();
  }
  return Pose(R, Eigen::Vector3d(T.topRightCorner<3, 1>()));
}

Eigen::Matrix4d Pose::matrix() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R();
  T.topRightCorner<3, 1>() = p;
  return T;
}

Eigen::Isometry3d Pose::isometry() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R();
  T.translation() = p;
  return T;
}

}  // namespace slict
