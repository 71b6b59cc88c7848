#pragma once
// Rigid poses. A Pose named T_a_b maps coordinates in frame b to frame a: p_a = T_a_b * p_b.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace slict {

struct Pose {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // rotation R_a_b, unit, Hamilton
  Eigen::Vector3d p = Eigen::Vector3d::Zero();            // position of b's origin in a

  Pose() = default;
  Pose(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation)
      : q(rotation.normalized()), p(translation) {}
  Pose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation)
      : q(Eigen::Quaterniond(rotation).normalized()), p(translation) {}
  static Pose identity() { return Pose(); }
  /// From a 4x4 homogeneous matrix; the rotation block is re-orthonormalised.
  static Pose from_matrix(const Eigen::Matrix4d& T);

  Eigen::Matrix3d R() const { return q.toRotationMatrix(); }
  Eigen::Matrix4d matrix() const;
  Eigen::Isometry3d isometry() const;

  Pose inverse() const {
    const Eigen::Quaterniond qi = q.conjugate();
    return Pose(qi, -(qi * p));
  }
  Pose operator*(const Pose& o) const { return Pose(q * o.q, p + q * o.p); }
  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return q * x + p; }
};

}  // namespace slict
