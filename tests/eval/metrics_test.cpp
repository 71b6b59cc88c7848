// ATE and RPE on cases computed by hand.
#include <gtest/gtest.h>

#include "slict/eval/metrics.hpp"
#include "test_util.hpp"

namespace slict::eval {
namespace {

using test::rz_deg;

TEST(Stats, HandComputed) {
  const Stats s = compute_stats({0.3, 0.0, 0.4, 0.0});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.rmse, 0.25);        // sqrt((0.09 + 0.16) / 4)
  EXPECT_DOUBLE_EQ(s.mean, 0.175);       // 0.7 / 4
  EXPECT_DOUBLE_EQ(s.median, 0.15);      // (0 + 0.3) / 2, even count
  EXPECT_NEAR(s.std, std::sqrt(0.031875), 1e-15);  // sqrt(0.0625 - 0.175^2), population
  EXPECT_EQ(s.min, 0.0);
  EXPECT_EQ(s.max, 0.4);
  EXPECT_DOUBLE_EQ(compute_stats({5, 1, 3}).median, 3.0);
  EXPECT_EQ(compute_stats({}).count, 0u);
}

// The hand-made 4-pose case (no alignment; rotations about z):
//   ref: p = (0,0,0) I, (1,0,0) I, (2,0,0) Rz90, (2,1,0) Rz90
//   est: p = (0,0,0) I, (1,0.3,0) I, (2,0,0.4) Rz90, (2,1,0) Rz100
// ATE: e = p_ref - p_est = 0, (0,-0.3,0), (0,0,-0.4), 0 -> |e| = 0, 0.3, 0.4, 0 (stats as above);
//      rotation errors 0, 0, 0, 10 deg -> rmse sqrt(100/4) = 5, mean 2.5, max 10;
//      per axis: x all 0; y rmse sqrt(0.09/4) = 0.15, mean -0.075; z rmse 0.2, mean -0.1, max |.| 0.4.
// RPE delta 1, E = (T_ref_i^-1 T_ref_j)^-1 (T_est_i^-1 T_est_j), with Rz(-90)(x, y) = (y, -x):
//   0-1: ref (I, (1,0,0)), est (I, (1,0.3,0)) -> E = (I, (0,0.3,0)): 0.3 m, 0 deg
//   1-2: ref (Rz90, (1,0,0)), est (Rz90, (1,-0.3,0.4)) -> E = (I, Rz(-90)(0,-0.3,0.4)): 0.5 m, 0 deg
//   2-3: ref (I, Rz(-90)(0,1,0) = (1,0,0)), est (Rz10, Rz(-90)(0,1,-0.4) = (1,0,-0.4)) -> E = (Rz10, (0,0,-0.4)):
//        0.4 m, 10 deg
//   translation: rmse sqrt(0.5/3), mean 0.4, median 0.4, std sqrt(0.02/3); rotation: mean 10/3, rmse sqrt(100/3).
// Segment RPE, L = 2 m (reference path lengths 0, 1, 2, 3):
//   0->2: ref (Rz90, (2,0,0)), est (Rz90, (2,0,0.4)) -> |t_E| = 0.4, 0 deg: 20 %, 0 deg/m
//   1->3: ref (Rz90, (1,1,0)), est (Rz100, (1,0.7,0)) -> E = (Rz10, Rz(-90)(0,-0.3,0)): 0.3 / 2 = 15 %, 5 deg/m
//   mean 17.5 %, 2.5 deg/m; no segment of 3.5 m.
struct FourPoses {
  std::vector<Pose> ref = {Pose(rz_deg(0), {0, 0, 0}), Pose(rz_deg(0), {1, 0, 0}), Pose(rz_deg(90), {2, 0, 0}),
                           Pose(rz_deg(90), {2, 1, 0})};
  std::vector<Pose> est = {Pose(rz_deg(0), {0, 0, 0}), Pose(rz_deg(0), {1, 0.3, 0}), Pose(rz_deg(90), {2, 0, 0.4}),
                           Pose(rz_deg(100), {2, 1, 0})};
};

TEST(Ate, HandMadeFourPoses) {
  const FourPoses c;
  const AteResult ate = compute_ate(c.ref, c.est);
  EXPECT_NEAR(ate.translation_m.rmse, 0.25, 1e-15);
  EXPECT_NEAR(ate.translation_m.mean, 0.175, 1e-15);
  EXPECT_NEAR(ate.translation_m.median, 0.15, 1e-15);
  EXPECT_NEAR(ate.translation_m.max, 0.4, 1e-15);
  EXPECT_NEAR(ate.rotation_deg.rmse, 5.0, 1e-12);
  EXPECT_NEAR(ate.rotation_deg.mean, 2.5, 1e-12);
  EXPECT_NEAR(ate.rotation_deg.max, 10.0, 1e-12);
  EXPECT_NEAR(ate.axis_m[0].rmse, 0.0, 1e-15);
  EXPECT_NEAR(ate.axis_m[1].rmse, 0.15, 1e-15);
  EXPECT_NEAR(ate.axis_m[1].mean, -0.075, 1e-15);
  EXPECT_NEAR(ate.axis_m[2].rmse, 0.2, 1e-15);
  EXPECT_NEAR(ate.axis_m[2].mean, -0.1, 1e-15);
  EXPECT_NEAR(ate.axis_m[2].max_abs, 0.4, 1e-15);
}

TEST(Rpe, HandMadeFourPosesPerFrame) {
  const FourPoses c;
  const FrameRpeResult r = compute_frame_rpe(c.ref, c.est, 1);
  EXPECT_EQ(r.translation_m.count, 3u);
  EXPECT_NEAR(r.translation_m.rmse, std::sqrt(0.5 / 3), 1e-12);
  EXPECT_NEAR(r.translation_m.mean, 0.4, 1e-12);
  EXPECT_NEAR(r.translation_m.median, 0.4, 1e-12);
  EXPECT_NEAR(r.translation_m.min, 0.3, 1e-12);
  EXPECT_NEAR(r.translation_m.max, 0.5, 1e-12);
  EXPECT_NEAR(r.translation_m.std, std::sqrt(0.02 / 3), 1e-12);
  EXPECT_NEAR(r.rotation_deg.mean, 10.0 / 3, 1e-12);
  EXPECT_NEAR(r.rotation_deg.rmse, std::sqrt(100.0 / 3), 1e-12);
  EXPECT_NEAR(r.rotation_deg.median, 0.0, 1e-12);
  EXPECT_EQ(compute_frame_rpe(c.ref, c.est, 3).translation_m.count, 1u);
  EXPECT_EQ(compute_frame_rpe(c.ref, c.est, 4).translation_m.count, 0u);
}

TEST(Rpe, HandMadeFourPosesSegments) {
  const FourPoses c;
  const SegmentRpeResult r = compute_segment_rpe(c.ref, c.est, {2.0, 3.5}, 1);
  ASSERT_EQ(r.per_length.size(), 2u);
  EXPECT_EQ(r.per_length[0].count, 2u);
  EXPECT_NEAR(r.per_length[0].translation_pct, 17.5, 1e-12);
  EXPECT_NEAR(r.per_length[0].rotation_deg_per_m, 2.5, 1e-12);
  EXPECT_EQ(r.per_length[1].count, 0u);
  EXPECT_EQ(r.count, 2u);
  EXPECT_NEAR(r.translation_pct, 17.5, 1e-12);
  // step 2: only the segment from pose 0.
  EXPECT_NEAR(compute_segment_rpe(c.ref, c.est, {2.0}, 2).translation_pct, 20.0, 1e-12);
}

/// A straight 100 m line along x in 0.5 m steps (201 poses).
std::vector<Pose> straight_line() {
  std::vector<Pose> out;
  for (int i = 0; i <= 200; ++i) out.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.5 * i, 0, 0));
  return out;
}

TEST(Rpe, SegmentsOnStraightLineWithScaleDrift) {
  // The estimate travels 2 % too far: every segment's error is exactly 2 % of its length.
  const std::vector<Pose> ref = straight_line();
  std::vector<Pose> est;
  for (const Pose& T : ref) est.emplace_back(T.q, 1.02 * T.p);
  const SegmentRpeResult r = compute_segment_rpe(ref, est, {10, 20, 50, 100, 150}, 1);
  for (size_t k = 0; k < 4; ++k) {
    const double L = r.per_length[k].length_m;
    EXPECT_EQ(r.per_length[k].count, static_cast<size_t>(200 - 2 * L + 1)) << L;  // starts 0 .. 200 - 2L
    EXPECT_NEAR(r.per_length[k].translation_pct, 2.0, 1e-9) << L;
    EXPECT_NEAR(r.per_length[k].rotation_deg_per_m, 0.0, 1e-12) << L;
  }
  EXPECT_EQ(r.per_length[4].count, 0u);  // longer than the path
  EXPECT_NEAR(r.translation_pct, 2.0, 1e-9);
}

TEST(Rpe, SegmentsOnStraightLineWithYawDrift) {
  // Heading drifts 0.001 rad per 0.5 m step, positions exact: a 10 m segment (20 steps) turns 0.02 rad,
  // i.e. 0.02 * 180 / pi / 10 deg/m, independent of where it starts.
  const std::vector<Pose> ref = straight_line();
  std::vector<Pose> est;
  for (size_t i = 0; i < ref.size(); ++i) {
    est.emplace_back(Eigen::Quaterniond(Eigen::AngleAxisd(0.001 * static_cast<double>(i), Eigen::Vector3d::UnitZ())),
                     ref[i].p);
  }
  const SegmentRpeResult r = compute_segment_rpe(ref, est, {10}, 5);
  EXPECT_EQ(r.per_length[0].count, 37u);  // starts 0, 5, ..., 180
  EXPECT_NEAR(r.per_length[0].rotation_deg_per_m, 0.02 * 180.0 / std::numbers::pi / 10.0, 1e-12);
}

TEST(Rotation, AngleIsAccurateNearZeroAndPi) {
  EXPECT_NEAR(rotation_angle_deg(rz_deg(1e-7).toRotationMatrix()), 1e-7, 1e-15);
  EXPECT_NEAR(rotation_angle_deg(rz_deg(179.9999).toRotationMatrix()), 179.9999, 1e-9);
  EXPECT_NEAR(rotation_angle_deg(Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix()),
              2.0 * 180.0 / std::numbers::pi, 1e-12);
}

}  // namespace
}  // namespace slict::eval
