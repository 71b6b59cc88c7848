// BALM alidarPose.csv reader: the real file and malformed ones.
#include <fstream>

#include <gtest/gtest.h>

#include "slict/io/balm_poses.hpp"

namespace slict::io {
namespace {

std::string write_tmp(const std::string& name, const std::string& text) {
  const std::string path = std::string(SLICT_TEST_TMP_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(BalmPoses, ParsesPosesAndTimes) {
  const std::string path = write_tmp("balm_ok.csv",
                                     "0,-1,0,1.5,\n1,0,0,-2,\n0,0,1,0.25,\n0,0,0,1630577758.569490,\n"
                                     "\n1,0,0,0,\n0,1,0,0,\n0,0,1,0,\n0,0,0,1630577759.068947,\n");
  auto poses = read_balm_poses(path);
  ASSERT_TRUE(poses.ok()) << poses.error().to_string();
  ASSERT_EQ(poses->size(), 2u);
  const Pose& T = (*poses)[0].pose;
  EXPECT_NEAR((T * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(1.5, -1, 0.25)).norm(), 0, 1e-12);  // p_world = R p + t
  EXPECT_EQ((*poses)[0].stamp.ns(), 1630577758569490000);
  EXPECT_EQ((*poses)[1].stamp.ns(), 1630577759068947000);
}

TEST(BalmPoses, ErrorsNameTheLine) {
  auto r = read_balm_poses(write_tmp("balm_bad1.csv", "1,0,0,0,\n0,1,0,0,\n0,0,1,x,\n0,0,0,1,\n"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("balm_bad1.csv:3"), std::string::npos) << r.error().message;
  r = read_balm_poses(write_tmp("balm_bad2.csv", "1,0,0,0,\n0,1,0,0,\n0,0,1,0,\n0,1,0,1,\n"));
  EXPECT_NE(r.error().message.find(":4: the 4th line"), std::string::npos) << r.error().message;
  r = read_balm_poses(write_tmp("balm_bad3.csv", "2,0,0,0,\n0,1,0,0,\n0,0,1,0,\n0,0,0,1,\n"));
  EXPECT_NE(r.error().message.find("no rotation"), std::string::npos) << r.error().message;
  r = read_balm_poses(write_tmp("balm_bad4.csv", "1,0,0,0,\n0,1,0,0,\n"));
  EXPECT_EQ(r.error().code, ErrorCode::kTruncated);
  EXPECT_EQ(read_balm_poses("/nonexistent.csv").error().code, ErrorCode::kNotFound);
}

#ifdef SLICT_HAVE_DATA
TEST(BalmPoses, RealFileHasSixteenNearlyStillPoses) {
  auto poses = read_balm_poses(std::string(SLICT_UNPACKED_DATA_DIR) + "/balm_head/alidarPose.csv");
  ASSERT_TRUE(poses.ok()) << poses.error().to_string();
  ASSERT_EQ(poses->size(), 16u);
  // README: pose 0 is within 9 mm and 0.15 deg of the identity; keyframes are 0.5 s apart; 6 cm in total.
  EXPECT_LT((*poses)[0].pose.p.norm(), 0.009);
  EXPECT_LT(Eigen::AngleAxisd((*poses)[0].pose.q).angle(), 0.15 * M_PI / 180);
  EXPECT_NEAR(((*poses)[1].stamp - (*poses)[0].stamp).seconds(), 0.5, 0.01);
  EXPECT_LT(((*poses)[15].pose.p - (*poses)[0].pose.p).norm(), 0.1);
}
#endif

}  // namespace
}  // namespace slict::io
