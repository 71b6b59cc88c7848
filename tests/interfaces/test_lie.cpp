// Property tests of the SO(3) helpers: Exp/Log inverse near identity and near pi, Jacobians against
// numeric differentiation, eq. (7) interpolation endpoints and geodesic property.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "slict/interfaces/lie.hpp"

namespace slict {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

Vector3d random_axis(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Vector3d(n(rng), n(rng), n(rng)).normalized();
}

double rotation_distance(const Matrix3d& A, const Matrix3d& B) { return lie::log_so3(A.transpose() * B).norm(); }

TEST(Lie, HatVee) {
  const Vector3d a(1, -2, 3), b(0.5, 4, -1);
  EXPECT_NEAR((lie::hat(a) * b - a.cross(b)).norm(), 0.0, 1e-15);
  EXPECT_EQ(lie::vee(lie::hat(a)), a);
}

TEST(Lie, ExpMatchesAngleAxis) {
  std::mt19937 rng(1);
  for (int i = 0; i < 100; ++i) {
    const Vector3d axis = random_axis(rng);
    const double angle = std::uniform_real_distribution<double>(0, M_PI)(rng);
    const Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    EXPECT_NEAR((lie::exp_so3(angle * axis) - R).norm(), 0.0, 1e-13);
  }
}

TEST(Lie, LogInvertsExpEverywhereIncludingNearZeroAndPi) {
  std::mt19937 rng(2);
  const double angles[] = {0.0, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3, 0.1, 1.0, 2.0, 3.0, M_PI - 1e-3, M_PI - 1e-6, M_PI - 1e-9};
  for (double angle : angles) {
    for (int i = 0; i < 20; ++i) {
      const Vector3d phi = angle * random_axis(rng);
      const Vector3d back = lie::log_so3(lie::exp_so3(phi));
      // Rotation-vector error relative to the angle, and absolute near 0.
      EXPECT_NEAR((back - phi).norm(), 0.0, 1e-9 * std::max(1.0, angle)) << "angle " << angle;
      // Exp(Log(R)) = R
      const Matrix3d R = lie::exp_so3(phi);
      EXPECT_NEAR((lie::exp_so3(lie::log_so3(R)) - R).norm(), 0.0, 1e-12) << "angle " << angle;
    }
  }
}

TEST(Lie, LogAtPiGivesAngleMinusOrPlusPi) {
  const Vector3d axis = Vector3d(1, 2, -1).normalized();
  const Matrix3d R = Eigen::AngleAxisd(M_PI, axis).toRotationMatrix();
  const Vector3d phi = lie::log_so3(R);
  EXPECT_NEAR(phi.norm(), M_PI, 1e-9);
  EXPECT_NEAR(std::abs(phi.normalized().dot(axis)), 1.0, 1e-9);
  EXPECT_NEAR((lie::exp_so3(phi) - R).norm(), 0.0, 1e-9);
}

// Exp(phi + d) ~= Exp(phi) Exp(Jr(phi) d): check Jr column by column with central differences.
TEST(Lie, RightJacobianMatchesNumeric) {
  std::mt19937 rng(3);
  for (double angle : {0.0, 1e-8, 1e-4, 0.3, 1.5, 3.0}) {
    const Vector3d phi = angle * random_axis(rng);
    const Matrix3d Jr = lie::right_jacobian(phi);
    const double h = 1e-6;
    Matrix3d numeric;
    for (int k = 0; k < 3; ++k) {
      const Vector3d d = h * Vector3d::Unit(k);
      const Matrix3d Rp = lie::exp_so3(phi + d), Rm = lie::exp_so3(phi - d);
      const Matrix3d R0t = lie::exp_so3(phi).transpose();
      numeric.col(k) = (lie::log_so3(R0t * Rp) - lie::log_so3(R0t * Rm)) / (2 * h);
    }
    EXPECT_NEAR((Jr - numeric).norm(), 0.0, 1e-8) << "angle " << angle;
  }
}

TEST(Lie, RightJacobianInverseIsInverse) {
  std::mt19937 rng(4);
  for (double angle : {0.0, 1e-8, 1e-4, 0.3, 1.5, 3.0, M_PI - 1e-4}) {
    const Vector3d phi = angle * random_axis(rng);
    const Matrix3d prod = lie::right_jacobian(phi) * lie::right_jacobian_inv(phi);
    EXPECT_NEAR((prod - Matrix3d::Identity()).norm(), 0.0, 1e-9) << "angle " << angle;
  }
}

// Log(Exp(phi) Exp(d)) ~= phi + Jr^-1(phi) d
TEST(Lie, RightJacobianInverseMatchesNumericLog) {
  std::mt19937 rng(5);
  for (double angle : {1e-6, 0.2, 2.5}) {
    const Vector3d phi = angle * random_axis(rng);
    const double h = 1e-6;
    Matrix3d numeric;
    for (int k = 0; k < 3; ++k) {
      const Vector3d d = h * Vector3d::Unit(k);
      numeric.col(k) = (lie::log_so3(lie::exp_so3(phi) * lie::exp_so3(d)) -
                        lie::log_so3(lie::exp_so3(phi) * lie::exp_so3(-d))) / (2 * h);
    }
    EXPECT_NEAR((lie::right_jacobian_inv(phi) - numeric).norm(), 0.0, 1e-7) << "angle " << angle;
  }
}

TEST(Lie, LeftJacobianRelation) {
  const Vector3d phi(0.3, -0.2, 0.9);
  // Jl(phi) = R Jr(phi)
  EXPECT_NEAR((lie::left_jacobian(phi) - lie::exp_so3(phi) * lie::right_jacobian(phi)).norm(), 0.0, 1e-12);
}

TEST(Lie, InterpolationEq7) {
  const Pose a(lie::exp_quat(Vector3d(0.1, 0.2, -0.3)), Vector3d(1, 2, 3));
  const Pose b(lie::exp_quat(Vector3d(-0.4, 0.5, 1.2)), Vector3d(-2, 0, 5));
  const Pose s0 = lie::interpolate(a, b, 0.0), s1 = lie::interpolate(a, b, 1.0);
  EXPECT_NEAR(rotation_distance(s0.R(), a.R()), 0.0, 1e-12);
  EXPECT_NEAR(rotation_distance(s1.R(), b.R()), 0.0, 1e-12);
  EXPECT_NEAR((s0.p - a.p).norm() + (s1.p - b.p).norm(), 0.0, 1e-12);
  // Geodesic: the angle from a grows linearly with s, and the rest remains to b.
  const double total = rotation_distance(a.R(), b.R());
  for (double s : {0.25, 0.5, 0.8}) {
    const Pose m = lie::interpolate(a, b, s);
    EXPECT_NEAR(rotation_distance(a.R(), m.R()), s * total, 1e-10);
    EXPECT_NEAR(rotation_distance(m.R(), b.R()), (1 - s) * total, 1e-10);
    EXPECT_NEAR((m.p - ((1 - s) * a.p + s * b.p)).norm(), 0.0, 1e-12);
  }
}

TEST(Lie, ExpSeriesAgreesWithAngleAxisAcrossItsThreshold) {
  // exp_quat uses a series below 0.25 rad: compare with Eigen's sin/cos form on both sides and at it.
  std::mt19937 rng(11);
  for (double angle : {1e-9, 1e-4, 0.01, 0.1, 0.2, 0.2499999, 0.25, 0.2500001, 0.7}) {
    for (int i = 0; i < 20; ++i) {
      const Vector3d axis = random_axis(rng);
      const Eigen::Quaterniond q = lie::exp_quat(angle * axis);
      const Eigen::Quaterniond ref(Eigen::AngleAxisd(angle, axis));
      EXPECT_NEAR(q.angularDistance(ref), 0.0, 1e-14) << angle;
      EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    }
  }
}

TEST(Lie, InterpolatorEqualsInterpolate) {
  const Pose a(lie::exp_quat(Vector3d(0.1, 0.2, -0.3)), Vector3d(1, 2, 3));
  const Pose b(lie::exp_quat(Vector3d(-0.4, 0.5, 1.2)), Vector3d(-2, 0, 5));
  const lie::Interpolator ab(a, b);
  for (double s : {-0.1, 0.0, 0.3, 0.5, 1.0, 1.2}) {
    const Pose x = ab.at(s), y = lie::interpolate(a, b, s);
    EXPECT_NEAR(rotation_distance(x.R(), y.R()), 0.0, 1e-14);
    EXPECT_NEAR((x.p - y.p).norm(), 0.0, 1e-14);
  }
}

TEST(Pose, ComposeInverseAndMatrix) {
  const Pose T_a_b(lie::exp_quat(Vector3d(0.3, -0.1, 2.0)), Vector3d(1, -1, 0.5));
  const Pose T_b_c(lie::exp_quat(Vector3d(-0.7, 0.2, 0.1)), Vector3d(0, 4, -2));
  const Vector3d p_c(0.2, 0.3, -0.4);
  EXPECT_NEAR(((T_a_b * T_b_c) * p_c - T_a_b * (T_b_c * p_c)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((T_a_b.inverse() * (T_a_b * p_c) - p_c).norm(), 0.0, 1e-12);
  const Pose back = Pose::from_matrix(T_a_b.matrix());
  EXPECT_NEAR((back.matrix() - T_a_b.matrix()).norm(), 0.0, 1e-12);
  // A 7-digit published rotation (KITTI calib_imu_to_velo) is accepted and orthonormalised.
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() << 9.999976e-01, 7.553071e-04, -2.035826e-03, -7.854027e-04, 9.998898e-01, -1.482298e-02,
      2.024406e-03, 1.482454e-02, 9.998881e-01;
  const Matrix3d R = Pose::from_matrix(T).R();
  EXPECT_NEAR((R * R.transpose() - Matrix3d::Identity()).norm(), 0.0, 1e-14);
  EXPECT_NEAR((R - T.topLeftCorner<3, 3>()).norm(), 0.0, 1e-6);
}

}  // namespace
}  // namespace slict
