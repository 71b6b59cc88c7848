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

TEST(Association, ByIndex) {
  const auto a = associate_by_index(5, 3);
  ASSERT_EQ(a.pairs.size(), 3u);
  EXPECT_EQ(a.pairs[2].est, 2u);
  EXPECT_EQ(a.pairs[2].ref, 2u);
  EXPECT_EQ(a.unmatched_est, 2u);
}

}  // namespace
}  // namespace slict::eval
