// Umeyama alignment against transforms we applied ourselves.
#include <gtest/gtest.h>

#include "slict/eval/alignment.hpp"
#include "test_util.hpp"

namespace slict::eval {
namespace {

std::vector<Eigen::Vector3d> positions(const std::vector<StampedPose>& poses) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& sp : poses) out.push_back(sp.pose.p);
  return out;
}

TEST(Umeyama, IdenticalPointsGiveIdentity) {
  const auto x = positions(test::curve(40));
  for (const bool with_scale : {false, true}) {
    const auto r = umeyama(x, x, with_scale);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_LT((r->S_ref_est.R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_LT(r->S_ref_est.t.norm(), 1e-12);
    EXPECT_NEAR(r->S_ref_est.scale, 1.0, 1e-12);
    EXPECT_FALSE(r->rotation_ambiguous);
  }
}

TEST(Umeyama, RecoversRigidTransformAndScale) {
  const auto x = positions(test::curve(60));
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()) * Eigen::AngleAxisd(-2.5, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  const Eigen::Vector3d t(12.5, -3.0, 40.0);
  for (const double scale : {1.0, 0.37, 2.5}) {
    std::vector<Eigen::Vector3d> y;
    for (const auto& p : x) y.push_back(scale * (R * p) + t);
    const auto r = umeyama(x, y, scale != 1.0);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_LT((r->S_ref_est.R - R).norm(), 1e-10);
    EXPECT_LT((r->S_ref_est.t - t).norm(), 1e-9);
    EXPECT_NEAR(r->S_ref_est.scale, scale, 1e-12);
    if (scale != 1.0) {
      // SE(3) alone cannot explain a scaled copy: the fit leaves residuals.
      const auto se3 = umeyama(x, y, false);
      EXPECT_EQ(se3->S_ref_est.scale, 1.0);
      double worst = 0;
      for (size_t i = 0; i < x.size(); ++i) worst = std::max(worst, (se3->S_ref_est.apply(x[i]) - y[i]).norm());
      EXPECT_GT(worst, 0.1);
    }
  }
}

TEST(Umeyama, ReflectionIsNeverReturned) {
  // y is a mirror image of x: the best proper rotation has det +1.
  const auto x = positions(test::curve(30));
  std::vector<Eigen::Vector3d> y;
  for (const auto& p : x) y.emplace_back(p.x(), p.y(), -p.z());
  const auto r = umeyama(x, y, false);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->S_ref_est.R.determinant(), 1.0, 1e-12);
  EXPECT_LT((r->S_ref_est.R.transpose() * r->S_ref_est.R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(Umeyama, DegenerateInputs) {
  // One point: translation only.
  const auto one = umeyama({Eigen::Vector3d(1, 2, 3)}, {Eigen::Vector3d(4, 4, 4)}, false);
  ASSERT_TRUE(one.ok());
  EXPECT_TRUE(one->rotation_ambiguous);
  EXPECT_EQ(one->S_ref_est.R, Eigen::Matrix3d::Identity());
  EXPECT_LT((one->S_ref_est.t - Eigen::Vector3d(3, 2, 1)).norm(), 1e-15);
  // Collinear: flagged, and the smallest rotation turning the line is chosen.
  std::vector<Eigen::Vector3d> x, y;
  for (int i = 0; i < 10; ++i) {
    x.emplace_back(i, 0, 0);
    y.emplace_back(0, 2.0 * i, 5);
  }
  const auto line = umeyama(x, y, true);
  ASSERT_TRUE(line.ok());
  EXPECT_TRUE(line->rotation_ambiguous);
  EXPECT_NEAR(line->S_ref_est.scale, 2.0, 1e-12);
  EXPECT_LT((line->S_ref_est.R - test::rz_deg(90).toRotationMatrix()).norm(), 1e-12);
  EXPECT_LT((line->S_ref_est.apply(x[7]) - y[7]).norm(), 1e-12);
  const auto same_line = umeyama(x, x, false);
  EXPECT_LT((same_line->S_ref_est.R - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  // Errors.
  EXPECT_FALSE(umeyama({}, {}, false).ok());
  EXPECT_FALSE(umeyama(x, std::vector<Eigen::Vector3d>(3), false).ok());
  EXPECT_FALSE(umeyama({Eigen::Vector3d(1, 2, 3)}, {Eigen::Vector3d(4, 4, 4)}, true).ok());  // no spread
  x[2].y() = std::nan("");
  EXPECT_FALSE(umeyama(x, y, false).ok());
}

}  // namespace
}  // namespace slict::eval
