// Time association: jitter, missing poses, each reference used once.
#include <gtest/gtest.h>

#include "slict/eval/association.hpp"
#include "test_util.hpp"

namespace slict::eval {
namespace {

std::vector<StampedPose> stamps_ms(const std::vector<double>& ms) {
  std::vector<StampedPose> out;
  for (const double t : ms) out.push_back(test::at(t * 1e-3, Eigen::Vector3d::Zero()));
  return out;
}

TEST(Association, JitterAndMissingPoses) {
  // Reference at 20 Hz, 0..500 ms, without the 250 ms pose. Estimate near every 50 ms with +-4 ms jitter,
  // plus one pose at 900 ms beyond the reference.
  std::vector<double> ref_ms;
  for (int k = 0; k <= 10; ++k) {
    if (k != 5) ref_ms.push_back(50.0 * k);
  }
  const std::vector<double> est_ms = {1, 47, 104, 149, 203, 252, 296, 351, 398, 453, 500, 900};
  const auto a = associate_by_time(stamps_ms(est_ms), stamps_ms(ref_ms), Duration::milliseconds(10));
  // est 252 has no reference within 10 ms (250 missing; 200 and 300 are 52 and 48 ms away); 900 has none.
  ASSERT_EQ(a.pairs.size(), 10u);
  const std::vector<size_t> expected_ref = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};  // indices into ref_ms
  const std::vector<size_t> expected_est = {0, 1, 2, 3, 4, 6, 7, 8, 9, 10};
  for (size_t i = 0; i < a.pairs.size(); ++i) {
    EXPECT_EQ(a.pairs[i].est, expected_est[i]);
    EXPECT_EQ(a.pairs[i].ref, expected_ref[i]);
  }
  EXPECT_EQ(a.unmatched_est, 2u);
  EXPECT_EQ(a.unmatched_ref, 0u);
  EXPECT_EQ(a.max_abs_dt, Duration::milliseconds(4));
}

TEST(Association, EachReferenceOnceAndTheCloserEstimateWins) {
  // Two estimates (104 and 99 ms) want the 100 ms reference: 99 is closer and gets it; 104 then takes
  // nothing (150 is 46 ms away). The estimate at 148 takes 150 even though 100 is its other neighbour.
  const auto a = associate_by_time(stamps_ms({104, 99, 148}), stamps_ms({100, 150}), Duration::milliseconds(10));
  ASSERT_EQ(a.pairs.size(), 2u);
  EXPECT_EQ(a.pairs[0].est, 1u);  // sorted by estimate time: 99 first
  EXPECT_EQ(a.pairs[0].ref, 0u);
  EXPECT_EQ(a.pairs[1].est, 2u);
  EXPECT_EQ(a.pairs[1].ref, 1u);
  EXPECT_EQ(a.unmatched_est, 1u);
}

TEST(Association, SecondNeighbourWhenTheNearestIsTaken) {
  // Reference 109 and 100 ms; estimates 104 and 101. 101 takes 100 (1 ms); 104 would prefer 100 (4 ms)
  // but it is taken, so 104 gets its other neighbour 109 (5 ms).
  const auto a = associate_by_time(stamps_ms({104, 101}), stamps_ms({109, 100}), Duration::milliseconds(6));
  ASSERT_EQ(a.pairs.size(), 2u);
  EXPECT_EQ(a.pairs[0].est, 1u);
  EXPECT_EQ(a.pairs[0].ref, 1u);
  EXPECT_EQ(a.pairs[1].est, 0u);
  EXPECT_EQ(a.pairs[1].ref, 0u);
}

TEST(Association, ToleranceIsInclusiveAndExactInNanoseconds) {
  std::vector<StampedPose> est = {test::at(0, Eigen::Vector3d::Zero())};
  std::vector<StampedPose> ref = {test::at(0, Eigen::Vector3d::Zero())};
  ref[0].stamp = Time::from_ns(10000000);
  EXPECT_EQ(associate_by_time(est, ref, Duration::milliseconds(10)).pairs.size(), 1u);
  ref[0].stamp = Time::from_ns(10000001);
  EXPECT_EQ(associate_by_time(est, ref, Duration::milliseconds(10)).pairs.size(), 0u);
}

/// A motion whose position is linear and whose rotation turns at a constant rate about a fixed axis, so that
/// linear interpolation and slerp between any two of its poses give its pose in between exactly.
StampedPose uniform_motion(double t_s) {
  const Eigen::Vector3d p = Eigen::Vector3d(3.0, -1.0, 0.2) * t_s + Eigen::Vector3d(5, 6, 7);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4 * t_s, Eigen::Vector3d(1, 2, 3).normalized()));
  return test::at(t_s, p, q);
}

std::vector<StampedPose> uniform_motion_at(double first_s, double step_s, int n) {
  std::vector<StampedPose> out;
  for (int k = 0; k < n; ++k) out.push_back(uniform_motion(first_s + step_s * k));
  return out;
}

/// The larger of the position difference (m) and the rotation difference (rad).
double difference(const Pose& a, const Pose& b) { return std::max((a.p - b.p).norm(), a.q.angularDistance(b.q)); }

TEST(AssociationInterpolated, ASparseReferenceGetsTheEstimateInterpolatedAtItsStamps) {
  // Reference at 10 Hz from 0 s; estimate states every 25 ms from 5 ms, off every reference stamp (slict's
  // states on KITTI: the sweep start and its middle, 5 ms from the GPS/INS stamps). Nearest-stamp pairs are
  // 5 ms apart, 15 mm at 3 m/s; interpolated they are exact.
  const auto ref = uniform_motion_at(0.0, 0.1, 11);
  const auto est = uniform_motion_at(0.005, 0.025, 40);  // 0.005 .. 0.980 s
  const PairedPoses p = associate_interpolated(est, ref, Duration::milliseconds(20), Duration::milliseconds(200));
  // 0.1 .. 0.9 s lie inside the estimate; 0 s is 5 ms before its first pose (the nearest, within 20 ms) and
  // 1.0 s 20 ms after its last (within 20 ms as well).
  ASSERT_EQ(p.association.pairs.size(), 11u);
  EXPECT_EQ(p.association.interpolated, 9u);
  EXPECT_EQ(p.stamps.front(), ref.front().stamp);
  EXPECT_EQ(p.stamps[5], ref[5].stamp);
  for (size_t i = 1; i + 1 < p.ref.size(); ++i) {
    EXPECT_LT(difference(p.est[i], p.ref[i]), 1e-9) << i;
    EXPECT_LT(difference(p.ref[i], ref[i].pose), 1e-12) << i;
  }
  EXPECT_EQ(p.association.pairs[1].ref, 1u);
  EXPECT_EQ(p.association.pairs[1].est, 4u);  // 0.080 and 0.105 s (estimate 3 and 4) around 0.1 s: 4 is nearer
  EXPECT_EQ(p.association.max_abs_dt, Duration::milliseconds(20));
  EXPECT_EQ(p.association.unmatched_ref, 0u);
  EXPECT_EQ(p.association.unmatched_est, 0u);

  // The same with nearest stamps: every pair 5 ms apart, 3.2 m/s x 5 ms = 16 mm.
  const Association nearest = associate_by_time(est, ref, Duration::milliseconds(20));
  ASSERT_EQ(nearest.pairs.size(), 11u);
  EXPECT_EQ(nearest.max_abs_dt, Duration::milliseconds(20));
  EXPECT_GT((est[nearest.pairs[5].est].pose.p - ref[nearest.pairs[5].ref].pose.p).norm(), 0.015);
}

TEST(AssociationInterpolated, ADenseReferenceIsInterpolatedAtTheEstimatesStamps) {
  // Reference at 200 Hz, estimate at 20 Hz, half a sample off: one pair per estimate pose.
  const auto ref = uniform_motion_at(0.0, 0.005, 201);
  const auto est = uniform_motion_at(0.0025, 0.05, 20);
  const PairedPoses p = associate_interpolated(est, ref, Duration::milliseconds(10), Duration::milliseconds(200));
  ASSERT_EQ(p.association.pairs.size(), 20u);
  EXPECT_EQ(p.association.interpolated, 20u);
  for (size_t i = 0; i < p.est.size(); ++i) {
    EXPECT_EQ(p.stamps[i], est[i].stamp);
    EXPECT_EQ(p.association.pairs[i].est, i);
    EXPECT_LT(difference(p.est[i], p.ref[i]), 1e-9) << i;
  }
  // The reference poses outside the estimate's span by more than the tolerance (0.9575 .. 1.0 s: 0.9625 on).
  EXPECT_EQ(p.association.unmatched_ref, 8u);
}

TEST(AssociationInterpolated, NoInterpolationAcrossAGapLongerThanTheBound) {
  // Estimate at 40 Hz over 0 .. 2 s without (0.8, 1.3) s; reference at 10 Hz from 0.01 s (20 poses, the sparser).
  std::vector<StampedPose> est;
  for (int k = 0; k <= 80; ++k) {
    if (k <= 32 || k >= 52) est.push_back(uniform_motion(0.025 * k));
  }
  const auto ref = uniform_motion_at(0.01, 0.1, 20);
  const PairedPoses p = associate_interpolated(est, ref, Duration::milliseconds(15), Duration::milliseconds(200));
  // Inside the hole only 0.81 s has an estimate pose within 15 ms (0.8 s: its nearest, not interpolated);
  // 0.91 .. 1.21 s have none and no bracket of at most 0.2 s.
  ASSERT_EQ(p.association.pairs.size(), 16u);
  EXPECT_EQ(p.association.interpolated, 15u);
  EXPECT_EQ(p.stamps[8], ref[8].stamp);
  EXPECT_EQ(p.stamps[9], ref[13].stamp);
  EXPECT_GT((p.est[8].p - p.ref[8].p).norm(), 0.03);  // 10 ms at 3.2 m/s, not interpolated
  EXPECT_LT((p.est[9].p - p.ref[9].p).norm(), 1e-9);
  // A bound longer than the hole interpolates across it.
  const PairedPoses wide = associate_interpolated(est, ref, Duration::milliseconds(15), Duration::milliseconds(600));
  EXPECT_EQ(wide.association.pairs.size(), 20u);
  EXPECT_EQ(wide.association.interpolated, 20u);
}

TEST(AssociationInterpolated, EmptyInputsHaveNoPairs) {
  const auto ref = uniform_motion_at(0.0, 0.1, 3);
  const PairedPoses p = associate_interpolated({}, ref, Duration::milliseconds(10), Duration::milliseconds(100));
  EXPECT_TRUE(p.association.pairs.empty());
  EXPECT_EQ(p.association.unmatched_ref, 3u);
}

TEST(Association, ByIndex) {
  const auto a = associate_by_index(5, 3);
  ASSERT_EQ(a.pairs.size(), 3u);
  EXPECT_EQ(a.pairs[2].est, 2u);
  EXPECT_EQ(a.pairs[2].ref, 2u);
  EXPECT_EQ(a.unmatched_est, 2u);
}

}  // namespace
}  // namespace slict::eval
