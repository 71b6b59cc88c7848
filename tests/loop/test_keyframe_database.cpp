// The keyframe database against brute force: K nearest and loop candidates on a random trajectory with
// revisits, while the tree grows and after poses are replaced; path length; bad input. Also the
// options' range checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>

#include "sim_scene.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/loop/keyframe_database.hpp"
#include "slict/loop/options.hpp"

namespace slict::loop {
namespace {

/// A random walk on a 30 m x 30 m area (it revisits places), 1 s and ~1 m per keyframe.
std::vector<Pose> random_walk(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> turn(-0.6, 0.6);
  std::vector<Pose> poses;
  double yaw = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    yaw += turn(rng);
    p += Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.05 * turn(rng));
    // Reflect at the borders so the walk stays in the area.
    for (int a = 0; a < 2; ++a) {
      if (std::abs(p[a]) > 15) {
        p[a] = std::copysign(30.0, p[a]) - p[a];
        yaw += 3.14159265358979323846;
      }
    }
    poses.push_back(test::yaw_pose(yaw, p));
  }
  return poses;
}

std::vector<size_t> brute_k_nearest(const std::vector<Pose>& poses, size_t count, const Eigen::Vector3d& q, size_t k) {
  std::vector<std::pair<double, size_t>> all;
  for (size_t i = 0; i < count; ++i) all.emplace_back((poses[i].p - q).squaredNorm(), i);
  std::sort(all.begin(), all.end());
  std::vector<size_t> out;
  for (size_t i = 0; i < std::min(k, all.size()); ++i) out.push_back(all[i].second);
  return out;
}

std::vector<size_t> brute_candidates(const std::vector<Pose>& poses, const std::vector<double>& path, size_t count,
                                     size_t query, const CandidateOptions& o) {
  std::vector<size_t> out;
  for (size_t i : brute_k_nearest(poses, count, poses[query].p, static_cast<size_t>(o.k_nearest) + 1)) {
    if (i == query) continue;
    const double dist = (poses[i].p - poses[query].p).norm();
    const double dt = std::abs(static_cast<double>(query) - static_cast<double>(i));  // 1 s per keyframe
    if (dist <= o.max_distance && dt >= o.min_time_separation.seconds() &&
        std::abs(path[query] - path[i]) >= o.min_path_separation) {
      out.push_back(i);
    }
  }
  return out;
}

std::vector<size_t> indices(const std::vector<LoopCandidate>& c) {
  std::vector<size_t> out;
  for (const LoopCandidate& x : c) out.push_back(x.index);
  return out;
}

TEST(KeyframeDatabase, NearestAndCandidatesMatchBruteForceWhileGrowing) {
  const std::vector<Pose> poses = random_walk(1500, 5);
  std::vector<double> path{0.0};
  for (size_t i = 1; i < poses.size(); ++i) path.push_back(path.back() + (poses[i].p - poses[i - 1].p).norm());
  CandidateOptions o;
  o.min_time_separation = Duration::seconds(20.0);
  o.min_path_separation = 15.0;
  o.max_distance = 4.0;
  KeyframeDatabase db;
  size_t with_candidates = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    ASSERT_TRUE(db.add(100 + i, Time::from_ns(static_cast<int64_t>(i) * 1000000000), poses[i]).ok());
    EXPECT_NEAR(db.at(i).path_length, path[i], 1e-9);
    if (i % 7 != 0) continue;
    EXPECT_EQ(db.k_nearest(poses[i].p + Eigen::Vector3d(0.3, -0.2, 0), 12),
              brute_k_nearest(poses, i + 1, poses[i].p + Eigen::Vector3d(0.3, -0.2, 0), 12));
    const auto got = db.candidates(i, o);
    EXPECT_EQ(indices(got), brute_candidates(poses, path, i + 1, i, o)) << "query " << i;
    for (const LoopCandidate& c : got) {
      EXPECT_EQ(c.id, 100 + c.index);
      EXPECT_EQ(c.time_separation.ns(), static_cast<int64_t>(i - c.index) * 1000000000);
    }
    if (!got.empty()) ++with_candidates;
  }
  EXPECT_GT(with_candidates, 50u);  // the walk does revisit places
}

TEST(KeyframeDatabase, UpdatedPosesAreSearchedAfterARebuild) {
  std::vector<Pose> poses = random_walk(400, 9);
  KeyframeDatabase db;
  for (size_t i = 0; i < poses.size(); ++i) ASSERT_TRUE(db.add(i, Time::from_ns(int64_t(i)), poses[i]).ok());
  // Shift the second half by 7 m (as a loop correction would).
  std::vector<std::pair<uint64_t, Pose>> updates;
  for (size_t i = 200; i < poses.size(); ++i) {
    poses[i].p += Eigen::Vector3d(7, 0, 0);
    updates.emplace_back(i, poses[i]);
  }
  ASSERT_TRUE(db.update_poses(updates).ok());
  for (size_t q = 0; q < poses.size(); q += 13) {
    EXPECT_EQ(db.k_nearest(poses[q].p, 9), brute_k_nearest(poses, poses.size(), poses[q].p, 9));
  }
  EXPECT_FALSE(db.update_poses({{9999, Pose()}}).ok());
  EXPECT_EQ(db.at(399).T_world_body.p, poses[399].p);  // a failed update changes nothing
  // A moved database keeps working.
  KeyframeDatabase moved = std::move(db);
  EXPECT_EQ(moved.k_nearest(poses[5].p, 3), brute_k_nearest(poses, poses.size(), poses[5].p, 3));
}

TEST(KeyframeDatabase, BadInput) {
  KeyframeDatabase db;
  EXPECT_TRUE(db.k_nearest(Eigen::Vector3d::Zero(), 3).empty());
  ASSERT_TRUE(db.add(1, Time::from_ns(0), Pose()).ok());
  EXPECT_FALSE(db.add(1, Time::from_ns(1), Pose()).ok());
  Pose nan;
  nan.p.x() = std::nan("");
  EXPECT_FALSE(db.add(2, Time::from_ns(1), nan).ok());
  EXPECT_EQ(db.size(), 1u);
  EXPECT_TRUE(db.candidates(5, CandidateOptions{}).empty());
  EXPECT_EQ(db.index_of(1), std::optional<size_t>(0));
  EXPECT_FALSE(db.index_of(2).has_value());
}

TEST(LoopOptions, DefaultsAreValidAndRangesAreChecked) {
  LoopOptions o;
  EXPECT_TRUE(o.validate().ok());
  o.icp.max_iterations = 0;
  auto s = o.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("icp.max_iterations"), std::string::npos) << s.error().message;
  LoopOptions p;
  p.candidates.min_time_separation = Duration::seconds(-1.0);
  ASSERT_FALSE(p.validate().ok());
  EXPECT_NE(p.validate().error().message.find("candidates.min_time_separation"), std::string::npos);
  IcpOptions icp;
  icp.correspondence_distances = {};
  EXPECT_FALSE(icp.validate().ok());
}

TEST(LoopOptions, LoadFromYamlRejectsUnknownKeys) {
  LoopOptions o;
  ASSERT_TRUE(load_options_from_string("icp: {max_iterations: 12, correspondence_distances: [1.0, 0.3]}\n"
                                       "candidates: {min_time_separation: 10}\n",
                                       o, "loop.yaml")
                  .ok());
  EXPECT_EQ(o.icp.max_iterations, 12);
  EXPECT_EQ(o.icp.correspondence_distances, (std::vector<double>{1.0, 0.3}));
  EXPECT_EQ(o.candidates.min_time_separation.ns(), 10000000000);
  LoopOptions p;
  const Status bad = load_options_from_string("pose_graph: {loop_kernal: huber}\n", p, "loop.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("pose_graph.loop_kernal"), std::string::npos) << bad.error().message;
  LoopOptions q;
  EXPECT_FALSE(load_options_from_string("icp: {correspondence_distances: [0.3, 1.0]}\n", q, "loop.yaml").ok());
}

TEST(KeyframeDatabase, RobotsHaveTheirOwnPathsAndAnotherRobotsKeyframeNeedsNoSeparation) {
  KeyframeDatabase db;
  // Robot 0 along x, robot 1 interleaved 1 m beside it, both a keyframe per metre at the same times.
  for (uint64_t i = 0; i < 5; ++i) {
    const Time t = Time::from_ns(static_cast<int64_t>(i) * 1000000000);
    ASSERT_TRUE(db.add(i, t, Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(double(i), 0, 0)), 0).ok());
    ASSERT_TRUE(db.add(100 + i, t, Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(double(i), 1, 0)), 1).ok());
  }
  // Each robot's path is its own: 4 m each, not the zig-zag between them.
  EXPECT_DOUBLE_EQ(db.at(*db.index_of(4)).path_length, 4.0);
  EXPECT_DOUBLE_EQ(db.at(*db.index_of(104)).path_length, 4.0);
  EXPECT_EQ(db.at(*db.index_of(104)).robot, 1u);
  CandidateOptions o;
  o.k_nearest = 10;
  o.max_distance = 1.5;
  o.min_time_separation = Duration::seconds(30.0);
  o.min_path_separation = 25.0;
  // Robot 1's last keyframe: its own are all too recent, robot 0's within 1.5 m are candidates, nearest first,
  // with the sum of both paths as their separation.
  const auto c = db.candidates(*db.index_of(104), o);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].id, 4u);
  EXPECT_TRUE(c[0].other_robot);
  EXPECT_DOUBLE_EQ(c[0].path_separation, 8.0);
  EXPECT_EQ(c[1].id, 3u);
  // Within one robot the separations still apply: nothing for robot 0's last keyframe from its own.
  for (const LoopCandidate& k : db.candidates(*db.index_of(4), o)) EXPECT_TRUE(k.other_robot);
}

}  // namespace
}  // namespace slict::loop
