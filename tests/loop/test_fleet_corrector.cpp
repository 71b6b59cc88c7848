// Several robots in one pose graph (FleetCorrector): robot 0, the anchor, drives around the courtyard; robot 1
// starts elsewhere in it with its own odometry frame (the identity at its start). Robot 1's keyframes are held
// until the relocaliser finds it in robot 0's map, its Correction then puts its frame where the truth says,
// and a loop between the two robots re-solves the one graph and corrects both.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "sim_scene.hpp"
#include "slict/loop/fleet_corrector.hpp"

namespace slict::loop {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// The true path: a 16 m x 4 m rectangle at y in [-3, 1], one keyframe per metre, sensor 1.5 m high.
Pose truth_pose(int i) {
  const int k = i % 40;
  if (k < 16) return test::yaw_pose(0, {-8.0 + k, -3, 1.5});
  if (k < 20) return test::yaw_pose(90 * kDeg, {8, -3.0 + (k - 16), 1.5});
  if (k < 36) return test::yaw_pose(180 * kDeg, {8.0 - (k - 20), 1, 1.5});
  return test::yaw_pose(270 * kDeg, {-8, 1.0 - (k - 36), 1.5});
}

Keyframe keyframe(uint32_t robot, uint64_t id, int place, const Pose& T_odom_body) {
  static const test::Scene scene = test::courtyard();
  test::LidarModel lidar;
  lidar.range_noise = 0.01;
  const Points points = test::scan(scene, truth_pose(place), lidar, static_cast<uint32_t>(1000 * robot + id + 1));
  auto cloud = std::make_shared<PointCloud>();
  for (const Eigen::Vector3d& p : points) {
    cloud->points.push_back(Point{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), 0.f,
                                  0, 0, 0});
  }
  Keyframe k;
  k.id = id;
  k.robot_id = robot;
  // One second per keyframe; ids beyond 2^30 (the test of a keyframe id no robot can reach) share the last stamp
  // rather than overflow the nanoseconds.
  k.stamp = Time::from_ns(static_cast<int64_t>(std::min<uint64_t>(1000 * robot + id + 1, uint64_t{1} << 30)) * 1000000000);
  k.T_world_body = T_odom_body;
  k.cloud_body = cloud;
  return k;
}

/// Robot 1 starts at place 22 (across the rectangle from robot 0's start, facing the other way); its odometry
/// frame is the identity there.
Pose robot1_odometry(int k) { return truth_pose(22).inverse() * truth_pose(22 + k); }

TEST(FleetCorrector, ARobotIsHeldThenRelocalisedIntoTheAnchorsMapAndALoopBetweenThemCorrectsBoth) {
  auto fleet = FleetCorrector::create(LoopOptions{}, 0);
  ASSERT_TRUE(fleet.ok()) << fleet.error().to_string();
  // Robot 1 before any map keyframe: held, nothing to search.
  auto first = fleet->add_keyframe(keyframe(1, 0, 22, robot1_odometry(0)));
  ASSERT_TRUE(first.ok()) << first.error().to_string();
  EXPECT_TRUE(first->corrections.empty());
  ASSERT_EQ(fleet->robots().size(), 1u);
  EXPECT_EQ(fleet->robots()[0].state, RobotState::kWaiting);
  EXPECT_EQ(fleet->robots()[0].held, 1u);
  // Robot 0 (the anchor) drives once around: its frame is the map frame.
  for (int i = 0; i < 40; ++i) {
    auto u = fleet->add_keyframe(keyframe(0, static_cast<uint64_t>(i), i, truth_pose(i)));
    ASSERT_TRUE(u.ok()) << u.error().to_string();
    EXPECT_FALSE(u->relocalization.has_value());
  }
  // Robot 1's next keyframes: relocalised (the truth is where its frame goes) within a few.
  std::optional<Correction> relocated;
  int k = 1;
  for (; k < 6 && !relocated; ++k) {
    auto u = fleet->add_keyframe(keyframe(1, static_cast<uint64_t>(k), 22 + k, robot1_odometry(k)));
    ASSERT_TRUE(u.ok()) << u.error().to_string();
    ASSERT_TRUE(u->relocalization.has_value());
    if (!u->relocalization->success) continue;
    ASSERT_EQ(u->corrections.size(), 1u);
    relocated = u->corrections.front();
  }
  ASSERT_TRUE(relocated) << fleet->robots()[1].reason;
  EXPECT_EQ(relocated->robot_id, 1u);
  EXPECT_LT(test::translation_error(relocated->T_world_epoch, truth_pose(22)), 0.1);
  EXPECT_LT(test::rotation_error_deg(relocated->T_world_epoch, truth_pose(22)), 0.5);
  ASSERT_EQ(relocated->poses.size(), static_cast<size_t>(k));  // every held keyframe, in the map frame
  for (const KeyframePose& kp : relocated->poses) {
    EXPECT_LT(test::translation_error(kp.T_world_body, truth_pose(22 + static_cast<int>(kp.id))), 0.1) << kp.id;
  }
  const auto status = fleet->robots();
  ASSERT_EQ(status.size(), 2u);
  EXPECT_EQ(status[1].state, RobotState::kLocalised);
  EXPECT_EQ(status[1].held, 0u);
  EXPECT_GT(status[1].covariance.trace(), 0.0);
  // Robot 1 drives on where robot 0 has been: a loop between the two robots corrects both.
  bool both = false;
  for (; k < 16 && !both; ++k) {
    auto u = fleet->add_keyframe(keyframe(1, static_cast<uint64_t>(k), 22 + k, robot1_odometry(k)));
    ASSERT_TRUE(u.ok()) << u.error().to_string();
    if (!u->result.accepted) continue;
    ASSERT_EQ(u->corrections.size(), 2u);
    EXPECT_EQ(u->corrections[0].robot_id, 0u);
    EXPECT_EQ(u->corrections[1].robot_id, 1u);
    EXPECT_GT(u->corrections[1].sequence, u->corrections[0].sequence);
    both = true;
  }
  EXPECT_TRUE(both);
  EXPECT_GE(fleet->closer().inter_robot_loops(), 1u);
  // One relocalisation edge, from a keyframe of robot 0 to one of robot 1; every edge (robot 0's own loops
  // included) measures what the truth says.
  size_t relocalization_edges = 0;
  for (const FleetEdge& e : fleet->edges()) {
    if (e.relocalization) {
      ++relocalization_edges;
      EXPECT_EQ(e.from_robot, 0u);
      EXPECT_EQ(e.to_robot, 1u);
    }
    const auto place = [](uint32_t robot, uint64_t id) { return robot == 0 ? static_cast<int>(id) : 22 + static_cast<int>(id); };
    const Pose truth = truth_pose(place(e.from_robot, e.from_id)).inverse() * truth_pose(place(e.to_robot, e.to_id));
    EXPECT_LT(test::translation_error(e.T_from_to, truth), 0.1);
  }
  EXPECT_EQ(relocalization_edges, 1u);
}

TEST(FleetCorrector, AWaitingRobotIsTriedAgainOnlyOnceItMovedRetryDistance) {
  // A fitness no registration reaches: every attempt fails, so each held keyframe may be one.
  for (const double retry : {0.0, 1.5}) {
    LoopOptions options;
    options.relocalization.max_fitness = 1e-9;
    options.relocalization.max_candidates = 1;  // one registration an attempt: the test is about when
    options.relocalization.yaw_seeds = 1;
    options.relocalization.retry_distance = retry;
    auto fleet = FleetCorrector::create(options, 0);
    ASSERT_TRUE(fleet.ok()) << fleet.error().to_string();
    for (int i = 0; i < 40; ++i) ASSERT_TRUE(fleet->add_keyframe(keyframe(0, static_cast<uint64_t>(i), i, truth_pose(i))).ok());
    std::vector<int> tried;
    for (int k = 0; k < 6; ++k) {  // 1 m apart, along one side of the rectangle
      auto u = fleet->add_keyframe(keyframe(1, static_cast<uint64_t>(k), 22 + k, robot1_odometry(k)));
      ASSERT_TRUE(u.ok()) << u.error().to_string();
      if (u->relocalization) {
        EXPECT_FALSE(u->relocalization->success);
        tried.push_back(k);
      }
    }
    const auto status = fleet->robots();
    EXPECT_EQ(status[1].state, RobotState::kWaiting);
    EXPECT_EQ(status[1].held, 6u);
    EXPECT_EQ(status[1].attempts, tried.size());
    if (retry == 0) {
      EXPECT_EQ(tried, (std::vector<int>{0, 1, 2, 3, 4, 5}));
    } else {
      EXPECT_EQ(tried, (std::vector<int>{0, 2, 4}));  // 2 m from the last one tried, never 1 m
    }
  }
}

TEST(FleetCorrector, BadKeyframesAreErrorsThatChangeNothing) {
  auto fleet = FleetCorrector::create(LoopOptions{}, 0);
  ASSERT_TRUE(fleet.ok());
  Keyframe k = keyframe(1, 0, 22, robot1_odometry(0));
  ASSERT_TRUE(fleet->add_keyframe(k).ok());
  auto twice = fleet->add_keyframe(k);
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message.find("given before"), std::string::npos) << twice.error().message;
  Keyframe no_cloud = keyframe(0, 1, 1, truth_pose(1));
  no_cloud.cloud_body = nullptr;
  auto e1 = fleet->add_keyframe(no_cloud);
  ASSERT_FALSE(e1.ok());
  EXPECT_NE(e1.error().message.find("no cloud"), std::string::npos);
  Keyframe nan = keyframe(0, 2, 2, truth_pose(2));
  nan.T_world_body.p.x() = std::nan("");
  auto e2 = fleet->add_keyframe(nan);
  ASSERT_FALSE(e2.ok());
  EXPECT_NE(e2.error().message.find("non-finite"), std::string::npos);
  Keyframe huge = keyframe(0, uint64_t{1} << 40, 3, truth_pose(3));
  EXPECT_FALSE(fleet->add_keyframe(huge).ok());
  ASSERT_EQ(fleet->robots().size(), 1u);  // robot 0 never got in
  EXPECT_EQ(fleet->robots()[0].held, 1u);
  EXPECT_EQ(fleet->closer().database().size(), 0u);
}

}  // namespace
}  // namespace slict::loop
