// The loop closer end to end on a simulated drive: 1.5 laps of a 40 m loop in the courtyard, keyframe
// clouds ray-cast at the true poses, odometry with injected drift. The revisit is found, registered and
// accepted; the corrected trajectory is much closer to the truth; an odometry that shifts its frame with
// each Correction gets the same poses (LoopCorrector); a
// keyframe whose cloud is from elsewhere is not accepted as a loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "sim_scene.hpp"
#include "slict/loop/loop_closer.hpp"
#include "slict/loop/loop_corrector.hpp"

namespace slict::loop {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr int kKeyframes = 60;

/// The true path: a 16 m x 4 m rectangle at y in [-3, 1], one keyframe per metre, sensor 1.5 m high.
Pose truth_pose(int i) {
  const int k = i % 40;
  Eigen::Vector3d p;
  double yaw;
  if (k < 16) {
    p = {-8.0 + k, -3, 1.5}, yaw = 0;
  } else if (k < 20) {
    p = {8, -3.0 + (k - 16), 1.5}, yaw = 90 * kDeg;
  } else if (k < 36) {
    p = {8.0 - (k - 20), 1, 1.5}, yaw = 180 * kDeg;
  } else {
    p = {-8, 1.0 - (k - 36), 1.5}, yaw = 270 * kDeg;
  }
  return test::yaw_pose(yaw, p);
}

/// Odometry: each true step with 0.1 deg of yaw bias and a 1 % scale error.
std::vector<Pose> drifted_odometry() {
  std::vector<Pose> odom{truth_pose(0)};
  for (int i = 1; i < kKeyframes; ++i) {
    Pose step = truth_pose(i - 1).inverse() * truth_pose(i);
    step.p *= 1.01;
    step = step * test::yaw_pose(0.1 * kDeg, Eigen::Vector3d::Zero());
    odom.push_back(odom.back() * step);
  }
  return odom;
}

const std::vector<Points>& keyframe_clouds() {
  static const std::vector<Points> clouds = [] {
    std::vector<Points> c;
    const test::Scene scene = test::courtyard();
    test::LidarModel lidar;
    lidar.range_noise = 0.01;
    for (int i = 0; i < kKeyframes; ++i) c.push_back(test::scan(scene, truth_pose(i), lidar, static_cast<uint32_t>(i + 1)));
    return c;
  }();
  return clouds;
}

Time stamp(int i) { return Time::from_ns(int64_t{1000000000} * i); }

/// What loop closure fixes: the consistency of the two passes over the same places. The largest error
/// of the relative pose between keyframe i (lap 1) and i + 40 (lap 2) against the truth. (Absolute errors
/// would also count the 1 % scale error of the odometry, which no loop on a closed path can observe.)
double max_revisit_error(const std::vector<std::pair<uint64_t, Pose>>& poses) {
  double e = 0;
  for (size_t i = 0; i + 40 < poses.size(); ++i) {
    const Pose estimate = poses[i].second.inverse() * poses[i + 40].second;
    const Pose truth = truth_pose(static_cast<int>(i)).inverse() * truth_pose(static_cast<int>(i + 40));
    e = std::max(e, test::translation_error(estimate, truth));
  }
  return e;
}

TEST(LoopCloser, ClosesTheSimulatedLoopAndReducesTheError) {
  const std::vector<Pose> odom = drifted_odometry();
  auto closer = LoopCloser::create(LoopOptions{});
  ASSERT_TRUE(closer.ok()) << closer.error().message;
  int first_accepted = -1;
  for (int i = 0; i < kKeyframes; ++i) {
    auto r = closer->add_keyframe(static_cast<uint64_t>(i), stamp(i), odom[static_cast<size_t>(i)],
                                  keyframe_clouds()[static_cast<size_t>(i)]);
    ASSERT_TRUE(r.ok()) << r.error().message;
    if (i < 30) {
      EXPECT_FALSE(r->found) << i;  // too recent for any candidate
    }
    if (!r->accepted) continue;
    if (first_accepted < 0) first_accepted = i;
    // No false loop: the loop edge's measured relative pose is the true one.
    const PoseGraphEdge& edge = closer->graph().edges().back();
    ASSERT_TRUE(edge.loop);
    const Pose truth = truth_pose(static_cast<int>(edge.from)).inverse() * truth_pose(static_cast<int>(edge.to));
    EXPECT_LT(test::translation_error(edge.T_from_to, truth), 0.05) << i << " matched " << edge.from;
    EXPECT_LT(test::rotation_error_deg(edge.T_from_to, truth), 0.5) << i << " matched " << edge.from;
    // T_world_odom maps the latest odometry pose onto its corrected pose.
    const Pose corrected_latest = closer->poses().back().second;
    EXPECT_EQ(closer->poses().back().first, static_cast<uint64_t>(i));
    EXPECT_LT(((closer->T_world_odom() * odom[static_cast<size_t>(i)]).p - corrected_latest.p).norm(), 1e-9);
  }
  std::vector<std::pair<uint64_t, Pose>> drifted;
  for (int i = 0; i < kKeyframes; ++i) drifted.emplace_back(static_cast<uint64_t>(i), odom[static_cast<size_t>(i)]);
  const double before = max_revisit_error(drifted);
  const double after = max_revisit_error(closer->poses());
  std::printf("simulated loop: %zu loops accepted (first at keyframe %d); revisit error %.3f m -> %.3f m\n",
              closer->loops_accepted(), first_accepted, before, after);
  EXPECT_GE(first_accepted, 30);  // min_time_separation
  EXPECT_LE(first_accepted, 45);
  EXPECT_GE(closer->loops_accepted(), 2u);
  EXPECT_GT(before, 0.5);
  EXPECT_LT(after, 0.25 * before);
}

TEST(LoopCorrector, AnOdometryThatShiftsItsFrameGetsTheSameCorrectedPoses) {
  // The lock-step use, the way slict_offline runs it: a keyframe goes in tagged with the odometry frame it
  // was made in; every Correction moves the odometry (here by the whole correction of its newest keyframe,
  // a new epoch). The closer, working in frame 0, must end with the poses of a closer fed the unshifted
  // odometry, and each Correction must say where the odometry's frame went.
  const std::vector<Pose> odom = drifted_odometry();
  auto plain = LoopCloser::create(LoopOptions{});
  auto corrector = LoopCorrector::create(LoopOptions{}, 3);
  ASSERT_TRUE(plain.ok() && corrector.ok());
  OdometryFrame frame;  // the shifting odometry's frame now: T_first_epoch = T_shift^-1
  Pose T_shift;         // what the shifting odometry has applied so far: its poses are T_shift * odom
  uint64_t sequence = 0;
  for (int i = 0; i < kKeyframes; ++i) {
    const auto k = static_cast<size_t>(i);
    auto cloud = std::make_shared<PointCloud>();
    for (const Eigen::Vector3d& p : keyframe_clouds()[k]) {
      cloud->points.push_back(Point{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
    }
    Keyframe kf{k, stamp(i), T_shift * odom[k], cloud, 3, frame};
    auto a = plain->add_keyframe(k, stamp(i), odom[k], *cloud);
    auto b = corrector->add_keyframe(kf);
    ASSERT_TRUE(a.ok() && b.ok()) << (b.ok() ? "" : b.error().message);
    EXPECT_EQ(a->accepted, b->result.accepted) << i;
    ASSERT_EQ(b->correction.has_value(), b->result.accepted) << i;
    if (!b->correction) continue;
    const Correction& c = *b->correction;
    EXPECT_TRUE(validate(c).ok());
    EXPECT_EQ(c.robot_id, 3u);
    EXPECT_GT(c.sequence, sequence);
    sequence = c.sequence;
    EXPECT_EQ(c.epoch, frame.epoch);
    ASSERT_EQ(c.poses.size(), k + 1);
    // The newest keyframe's frame pose, moved by T_world_epoch, is its corrected pose.
    EXPECT_LT(((c.T_world_epoch * kf.T_world_body).p - c.poses.back().T_world_body.p).norm(), 1e-9);
    // The odometry takes the correction as a shift G = T_world_epoch: its frame becomes the world.
    T_shift = c.T_world_epoch * T_shift;
    frame.epoch += 1;
    frame.T_first_epoch = frame.T_first_epoch * c.T_world_epoch.inverse();
  }
  ASSERT_GE(plain->loops_accepted(), 1u);
  EXPECT_GE(frame.epoch, 1u);
  const auto pa = plain->poses();
  const auto pb = corrector->closer().poses();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_LT((pa[i].second.p - pb[i].second.p).norm(), 1e-6) << i;
    EXPECT_LT(pa[i].second.q.angularDistance(pb[i].second.q), 1e-7) << i;
  }
}

TEST(LoopCorrector, RefusesKeyframesOfAnotherRobotOrWithoutACloud) {
  auto corrector = LoopCorrector::create(LoopOptions{}, 1);
  ASSERT_TRUE(corrector.ok());
  Keyframe kf;
  kf.robot_id = 1;
  auto no_cloud = corrector->add_keyframe(kf);
  ASSERT_FALSE(no_cloud.ok());
  EXPECT_NE(no_cloud.error().message.find("no cloud"), std::string::npos) << no_cloud.error().message;
  kf.cloud_body = std::make_shared<PointCloud>();
  kf.robot_id = 2;
  auto other = corrector->add_keyframe(kf);
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.error().message.find("robot 2"), std::string::npos) << other.error().message;
}

TEST(LoopCloser, ACloudFromElsewhereIsNotAcceptedAsALoop) {
  // Keyframe 40 claims (by odometry) to be back at the start, but its cloud was taken 9 m away on the
  // other side of a column: the registration must not turn that into a loop constraint.
  const std::vector<Pose> odom = drifted_odometry();
  LoopOptions options;
  options.candidates.min_time_separation = Duration::seconds(39.5);  // only keyframe 40 may find a loop
  auto closer = LoopCloser::create(options);
  ASSERT_TRUE(closer.ok());
  for (int i = 0; i < 40; ++i) {
    const auto k = static_cast<size_t>(i);
    ASSERT_TRUE(closer->add_keyframe(k, stamp(i), odom[k], keyframe_clouds()[k]).ok());
  }
  test::LidarModel lidar;
  const Points elsewhere = test::scan(test::courtyard(), test::yaw_pose(1.2, {1.0, 8.0, 1.5}), lidar, 99);
  auto r = closer->add_keyframe(40, stamp(40), odom[40], elsewhere);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->found);
  EXPECT_FALSE(r->accepted) << r->reason;
  EXPECT_EQ(closer->loops_accepted(), 0u);
  std::printf("cloud from elsewhere: %s\n", r->reason.c_str());
}

TEST(LoopCloser, SearchesAgainOnlyAfterSearchSpacingMetresOfPath) {
  // Keyframes 1 m apart along the path: with 3.5 m of spacing every fourth keyframe is searched.
  LoopOptions options;
  options.candidates.search_spacing = 3.5;
  auto closer = LoopCloser::create(options);
  ASSERT_TRUE(closer.ok());
  for (int i = 0; i < 20; ++i) {
    const auto k = static_cast<size_t>(i);
    auto r = closer->add_keyframe(k, stamp(i), truth_pose(i), keyframe_clouds()[k]);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->searched, i % 4 == 0) << i << ": " << r->reason;
  }
}

TEST(LoopCloser, KeepsSeveralLoopsPerKeyframeSpreadAlongThePath) {
  // Local constraints at several path separations: candidates 4 m or more back, each registered one at
  // least 5 m of path from the others, up to two edges kept per keyframe. Every kept edge is the true
  // relative pose, and the graph holds exactly the kept edges.
  const std::vector<Pose> odom = drifted_odometry();
  LoopOptions options;
  options.candidates.min_time_separation = Duration::seconds(0);
  options.candidates.min_path_separation = 4;
  options.candidates.max_distance = 12;
  options.candidates.k_nearest = 20;
  options.candidates.candidate_spacing = 5;
  options.candidates.max_registrations = 3;
  options.candidates.max_loops = 2;
  options.candidates.cooldown_keyframes = 0;
  auto closer = LoopCloser::create(options);
  ASSERT_TRUE(closer.ok());
  size_t with_two = 0, kept = 0;
  for (int i = 0; i < 30; ++i) {
    const auto k = static_cast<size_t>(i);
    auto r = closer->add_keyframe(k, stamp(i), odom[k], keyframe_clouds()[k]);
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_LE(r->checks.size(), 3u);
    std::vector<double> separations;
    for (const CandidateCheck& c : r->checks) {
      EXPECT_GE(c.candidate.path_separation, 4.0 - 1e-9);
      for (double s : separations) EXPECT_GE(std::abs(s - c.candidate.path_separation), 5.0 - 1e-9) << i;
      separations.push_back(c.candidate.path_separation);
      if (!c.in_graph) continue;
      EXPECT_TRUE(c.accepted);
      ++kept;
      const Pose truth = truth_pose(static_cast<int>(c.candidate.id)).inverse() * truth_pose(i);
      EXPECT_LT(test::translation_error(c.T_candidate_query, truth), 0.05) << i << " matched " << c.candidate.id;
      EXPECT_LT(test::rotation_error_deg(c.T_candidate_query, truth), 0.5) << i << " matched " << c.candidate.id;
    }
    const auto in_graph = std::count_if(r->checks.begin(), r->checks.end(), [](const CandidateCheck& c) { return c.in_graph; });
    EXPECT_LE(in_graph, 2);
    EXPECT_EQ(r->accepted, in_graph > 0) << i;
    with_two += in_graph == 2 ? 1u : 0u;
  }
  size_t loop_edges = 0;
  for (const PoseGraphEdge& e : closer->graph().edges()) loop_edges += e.loop ? 1u : 0u;
  EXPECT_EQ(loop_edges, kept);
  EXPECT_EQ(closer->loops_accepted(), kept);
  EXPECT_GE(with_two, 5u);
}

TEST(LoopCloser, DisabledDuplicateAndInvalid) {
  LoopOptions options;
  options.enabled = false;
  auto closer = LoopCloser::create(options);
  ASSERT_TRUE(closer.ok());
  auto r = closer->add_keyframe(1, stamp(0), Pose(), keyframe_clouds()[0]);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->searched);
  EXPECT_FALSE(closer->add_keyframe(1, stamp(1), Pose(), keyframe_clouds()[1]).ok());
  options.icp.max_iterations = -3;
  EXPECT_FALSE(LoopCloser::create(options).ok());
}

}  // namespace
}  // namespace slict::loop
