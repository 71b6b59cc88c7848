// The real KITTI OXTS reference (shared/data) against itself moved by a known SE(3) and scaled:
// the alignment must recover the transform, and the errors after it must vanish.
#include <gtest/gtest.h>

#include "slict/eval/evaluation.hpp"
#include "slict/interfaces/trajectory_io.hpp"

namespace slict::eval {
namespace {

const std::string kGt = std::string(SLICT_DATA_DIR) + "/kitti_0005_head.gt.tum";

std::vector<StampedPose> load_gt() {
  auto r = read_trajectory(kGt, TrajectoryFormat::kTum);
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? *r : std::vector<StampedPose>{};
}

TEST(RealData, KittiGroundTruthReadsExactly) {
  const auto gt = load_gt();
  ASSERT_EQ(gt.size(), 77u);
  EXPECT_EQ(gt.front().stamp.ns(), 1317042272349659964);  // README: frame 0 is 1317042272.349659964
  EXPECT_EQ(gt[1].stamp.ns(), 1317042272459792166);
  EXPECT_LT(gt.front().pose.p.norm(), 1e-12);
  const auto text = format_trajectory(gt, TrajectoryFormat::kTum);
  EXPECT_EQ(text->substr(0, 21), "1317042272.349659964 ");
}

TEST(RealData, AlignmentRecoversKnownSe3AndScale) {
  const auto gt = load_gt();
  ASSERT_FALSE(gt.empty());
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(-120.0, 45.5, 3.25);
  for (const double scale : {1.0, 0.62}) {
    // est = scale * R * p_gt + t, so the alignment S_ref_est is (1/scale, R^T, -R^T t / scale).
    std::vector<StampedPose> est;
    for (const auto& sp : gt) est.push_back({sp.stamp, Pose(Eigen::Matrix3d(R * sp.pose.R()), scale * (R * sp.pose.p) + t)});
    EvalOptions o;
    o.align = scale == 1.0 ? AlignMode::kSe3 : AlignMode::kSim3;
    o.segment_lengths_m = {10, 20, 30, 40, 50, 60, 70, 80};  // given: the default scales to the path
    const auto ev = evaluate(est, gt, o);
    ASSERT_TRUE(ev.ok()) << ev.error().message;
    EXPECT_EQ(ev->association.pairs.size(), 77u);
    const Similarity& S = ev->alignment.S_ref_est;
    EXPECT_NEAR(S.scale, 1.0 / scale, 1e-9);
    EXPECT_LT((S.R - R.transpose()).norm(), 1e-8);
    EXPECT_LT((S.t + R.transpose() * t / scale).norm(), 1e-6);
    EXPECT_LT(ev->ate.translation_m.max, 1e-8);
    EXPECT_LT(ev->ate.rotation_deg.max, 1e-6);
    EXPECT_LT(ev->rpe_frames.translation_m.max, 1e-9);
    // The drive is 27.9 m long (README): 10 m and 20 m segments exist, 30 m ones do not.
    EXPECT_GT(ev->rpe_segments.per_length[0].count, 0u);
    EXPECT_GT(ev->rpe_segments.per_length[1].count, 0u);
    EXPECT_EQ(ev->rpe_segments.per_length[2].count, 0u);
    EXPECT_LT(ev->rpe_segments.translation_pct, 1e-8);
  }
}

}  // namespace
}  // namespace slict::eval
