// slict_offline's summary of loop rejections: causes grouped, each number shown as the range it took.
#include <gtest/gtest.h>

#include "loop_report.hpp"

namespace slict::offline {
namespace {

TEST(LoopReport, RejectionsShowTheThresholdAndTheRangeOfTheMeasuredValues) {
  const std::vector<std::string> reasons = {
      "inlier ratio 0.31 below min_inlier_ratio 0.4",        "fitness 0.52 m above max_fitness 0.3 m",
      "inlier ratio 0.12 below min_inlier_ratio 0.4",        "inlier ratio 0.2 below min_inlier_ratio 0.4",
      "correction of 1.5 m beyond the odometry bound 1.1 m", "correction of 2.25 m beyond the odometry bound 1.35 m",
      "ICP did not converge: too few correspondences",
  };
  const auto groups = summarise_rejections(reasons);
  ASSERT_EQ(groups.size(), 4u);
  EXPECT_EQ(groups[0].first, "inlier ratio 0.12-0.31 below min_inlier_ratio 0.4");
  EXPECT_EQ(groups[0].second, 3u);
  EXPECT_EQ(groups[1].first, "correction of 1.5-2.25 m beyond the odometry bound 1.1-1.35 m");
  EXPECT_EQ(groups[1].second, 2u);
  // One of a kind: the numbers as they were, no '#' anywhere.
  EXPECT_EQ(groups[2].first, "ICP did not converge: too few correspondences");
  EXPECT_EQ(groups[3].first, "fitness 0.52 m above max_fitness 0.3 m");
  for (const auto& [text, n] : groups) EXPECT_EQ(text.find('#'), std::string::npos) << text;
}

TEST(LoopReport, RangesOrderNumbersByValueNotByText) {
  const auto groups = summarise_rejections({"translation observability 9e-05 below 0.001 (degenerate geometry)",
                                            "translation observability 0.0004 below 0.001 (degenerate geometry)",
                                            "yaw -1 deg", "yaw -3.5 deg"});
  ASSERT_EQ(groups.size(), 2u);
  // 9e-05 < 0.0004, though "9e-05" sorts after "0.0004" as text.
  EXPECT_EQ(groups[0].first, "translation observability 9e-05-0.0004 below 0.001 (degenerate geometry)");
  EXPECT_EQ(groups[1].first, "yaw -3.5 to -1 deg");  // a negative low end: "to", not a second minus sign
  EXPECT_TRUE(summarise_rejections({}).empty());
}

}  // namespace
}  // namespace slict::offline
