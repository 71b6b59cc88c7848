// PoseTrajectory (pose_trajectory.hpp): construction checks, interpolation (eq. 6) and extrapolation.
#include <vector>

#include <gtest/gtest.h>

#include "slict/interfaces/lie.hpp"
#include "slict/odometry/pose_trajectory.hpp"

namespace slict::odometry {
namespace {

Pose pose(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& p) {
  return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized())), p);
}

std::vector<StampedPose> three_poses() {
  return {StampedPose{Time::from_ns(1'000), pose(0.1, {0, 0, 1}, {0, 0, 0})},
          StampedPose{Time::from_ns(2'000), pose(0.9, {1, 2, 3}, {1, 0, 0})},
          StampedPose{Time::from_ns(4'000), pose(2.5, {0, 1, 0}, {1, 2, 0})}};
}

double rot_err(const Pose& a, const Pose& b) { return lie::log_quat(a.q.conjugate() * b.q).norm(); }

TEST(PoseTrajectory, RejectsEmptyAndUnsortedInput) {
  EXPECT_FALSE(PoseTrajectory::create({}).ok());
  std::vector<StampedPose> poses = three_poses();
  poses[2].stamp = poses[1].stamp;
  const auto r = PoseTrajectory::create(poses);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("index 2"), std::string::npos);
}

TEST(PoseTrajectory, InterpolatesLikeEquationSevenAndExtrapolatesAlongTheEndSegments) {
  const std::vector<StampedPose> poses = three_poses();
  const auto traj = PoseTrajectory::create(poses);
  ASSERT_TRUE(traj.ok());
  EXPECT_EQ(traj->start(), Time::from_ns(1'000));
  EXPECT_EQ(traj->end(), Time::from_ns(4'000));
  struct Case {
    int64_t t_ns;
    size_t a;
    double s;
  };
  for (const Case c : {Case{1'000, 0, 0.0}, Case{1'250, 0, 0.25}, Case{2'000, 1, 0.0}, Case{3'500, 1, 0.75},
                       Case{4'000, 1, 1.0}, Case{500, 0, -0.5}, Case{5'000, 1, 1.5}}) {
    const Time t = Time::from_ns(c.t_ns);
    EXPECT_EQ(traj->segment_index(t), c.a) << c.t_ns;
    const Pose expected = lie::interpolate(poses[c.a].pose, poses[c.a + 1].pose, c.s);
    const Pose got = traj->pose_at(t);
    EXPECT_LT(rot_err(got, expected), 1e-12) << c.t_ns;
    EXPECT_LT((got.p - expected.p).norm(), 1e-12) << c.t_ns;
  }
  EXPECT_TRUE(traj->covers(Time::from_ns(4'000)));
  EXPECT_FALSE(traj->covers(Time::from_ns(4'001)));
}

TEST(PoseTrajectory, OnePoseIsConstant) {
  const auto traj = PoseTrajectory::create({three_poses()[1]});
  ASSERT_TRUE(traj.ok());
  const Pose got = traj->pose_at(Time::from_ns(123'456));
  EXPECT_LT(rot_err(got, three_poses()[1].pose), 1e-15);
  EXPECT_LT((got.p - three_poses()[1].pose.p).norm(), 1e-15);
}

}  // namespace
}  // namespace slict::odometry
