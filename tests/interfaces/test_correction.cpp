// CorrectionTracker (interfaces/correction.hpp) against hand-computed poses: no correction yet, listed and
// unlisted keyframes, keyframes of several epochs, a keyframe that arrives after its correction, stale and
// invalid corrections, and any arrival order giving the same poses; newest_per_robot() against hand-picked
// indices and against accepting every correction in turn.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include "slict/interfaces/correction.hpp"

namespace slict {
namespace {

constexpr double kPi = 3.14159265358979323846;

Pose yaw(double deg, const Eigen::Vector3d& p) {
  return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(deg * kPi / 180.0, Eigen::Vector3d::UnitZ())), p);
}
Pose at(double x, double y, double z) { return Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(x, y, z)); }

void expect_pose(const std::optional<Pose>& actual, const Pose& expected, const std::string& what) {
  ASSERT_TRUE(actual.has_value()) << what;
  EXPECT_LT((actual->p - expected.p).norm(), 1e-12) << what << ": " << actual->p.transpose();
  EXPECT_LT(actual->q.angularDistance(expected.q), 1e-12) << what;
}

// Frame 1 is frame 0 turned by 90 deg about z and moved 1 m along x.
const OdometryFrame kFrame0{};
const OdometryFrame kFrame1{1, yaw(90, {1, 0, 0})};
const OdometryFrame kFrame2{2, at(10, 0, 0)};

/// Sequence `seq`: frame 1 goes 5 m up in the world; keyframe 1 is listed at `listed`.
Correction lift(uint64_t seq, const Pose& listed = at(0, 0, 7)) {
  Correction c;
  c.sequence = seq;
  c.epoch = 1;
  c.T_first_epoch = kFrame1.T_first_epoch;
  c.T_world_epoch = at(0, 0, 5);
  c.poses = {{1, listed}};
  return c;
}

TEST(CorrectionTracker, WithoutACorrectionAKeyframeIsItsPoseInFrameZero) {
  CorrectionTracker t;
  ASSERT_TRUE(t.add_keyframe(3, kFrame0, at(0, 1, 0)).ok());
  ASSERT_TRUE(t.add_keyframe(7, kFrame1, at(2, 0, 0)).ok());
  expect_pose(t.world_pose(3), at(0, 1, 0), "epoch 0");
  // Rz(90) (2, 0, 0) + (1, 0, 0) = (1, 2, 0), turned by 90 deg.
  expect_pose(t.world_pose(7), yaw(90, {1, 2, 0}), "epoch 1");
  EXPECT_FALSE(t.world_pose(4).has_value());
  EXPECT_FALSE(t.has_correction());
}

TEST(CorrectionTracker, ListedKeyframesTakeTheirPoseAndTheOthersMoveWithTheirFrame) {
  CorrectionTracker t;
  ASSERT_TRUE(t.add_keyframe(1, kFrame0, at(0, 0, 0)).ok());
  ASSERT_TRUE(t.add_keyframe(3, kFrame0, at(0, 1, 0)).ok());
  ASSERT_TRUE(t.add_keyframe(7, kFrame1, at(2, 0, 0)).ok());
  ASSERT_TRUE(t.add_keyframe(8, kFrame2, at(0, 0, 0)).ok());
  auto accepted = t.accept(lift(1));
  ASSERT_TRUE(accepted.ok()) << accepted.error().message;
  EXPECT_TRUE(*accepted);
  expect_pose(t.world_pose(1), at(0, 0, 7), "listed");
  // Epoch 1, the correction's: T_world_epoch (2, 0, 0) = (2, 0, 5).
  expect_pose(t.world_pose(7), at(2, 0, 5), "epoch 1");
  // Epoch 0: T_first_1^-1 = (Rz(-90), (0, 1, 0)); (0, 1, 0) -> (1, 0, 0) + (0, 1, 0), lifted by 5.
  expect_pose(t.world_pose(3), yaw(-90, {1, 1, 5}), "epoch 0");
  // Epoch 2, newer than the correction's frame: (10, 0, 0) -> Rz(-90) (10, 0, 0) + (0, 1, 5) = (0, -9, 5).
  expect_pose(t.world_pose(8), yaw(-90, {0, -9, 5}), "epoch 2");
  // The pose as made, in frame 0, is kept.
  expect_pose(t.first_frame_pose(7), yaw(90, {1, 2, 0}), "first frame");
}

TEST(CorrectionTracker, AKeyframeArrivingAfterItsCorrectionTakesTheListedPose) {
  CorrectionTracker t;
  Correction c = lift(1);
  c.poses.push_back({9, at(4, 4, 4)});
  ASSERT_TRUE(t.accept(c).ok());
  expect_pose(t.world_pose(9), at(4, 4, 4), "before the keyframe");
  ASSERT_TRUE(t.add_keyframe(9, kFrame1, at(-3, 0, 0)).ok());
  expect_pose(t.world_pose(9), at(4, 4, 4), "after the keyframe");
  // A later keyframe, not listed, moves with its frame.
  ASSERT_TRUE(t.add_keyframe(10, kFrame1, at(-3, 0, 0)).ok());
  expect_pose(t.world_pose(10), at(-3, 0, 5), "not listed");
}

TEST(CorrectionTracker, AStaleCorrectionIsIgnored) {
  CorrectionTracker t;
  ASSERT_TRUE(t.add_keyframe(1, kFrame0, at(0, 0, 0)).ok());
  ASSERT_TRUE(*t.accept(lift(2, at(0, 0, 2))));
  auto older = t.accept(lift(1, at(0, 0, 1)));
  ASSERT_TRUE(older.ok());
  EXPECT_FALSE(*older);
  auto same = t.accept(lift(2, at(0, 0, 3)));
  ASSERT_TRUE(same.ok());
  EXPECT_FALSE(*same);
  expect_pose(t.world_pose(1), at(0, 0, 2), "the newest");
  EXPECT_EQ(t.correction().sequence, 2u);
  EXPECT_TRUE(*t.accept(lift(3, at(0, 0, 3))));
  expect_pose(t.world_pose(1), at(0, 0, 3), "newer");
}

TEST(CorrectionTracker, AnInvalidCorrectionIsAnErrorNamingTheProblemAndChangesNothing) {
  CorrectionTracker t;
  ASSERT_TRUE(t.add_keyframe(1, kFrame0, at(0, 0, 0)).ok());
  ASSERT_TRUE(*t.accept(lift(1)));
  auto expect_refused = [&](const Correction& c, const std::string& names) {
    auto r = t.accept(c);
    ASSERT_FALSE(r.ok()) << names;
    EXPECT_NE(r.error().message.find(names), std::string::npos) << r.error().message;
    expect_pose(t.world_pose(1), at(0, 0, 7), "unchanged after " + names);
  };
  Correction nan = lift(2);
  nan.poses.push_back({5, at(std::numeric_limits<double>::quiet_NaN(), 0, 0)});
  expect_refused(nan, "keyframe 5 is not finite");
  Correction twice = lift(2);
  twice.poses.push_back({1, at(0, 0, 1)});
  expect_refused(twice, "keyframe 1 is listed twice");
  Correction long_q = lift(2);
  long_q.poses[0].T_world_body.q.coeffs() *= 1.01;
  expect_refused(long_q, "non-unit quaternion");
  Correction frame = lift(2);
  frame.T_world_epoch.p.z() = std::numeric_limits<double>::infinity();
  expect_refused(frame, "T_world_epoch is not finite");
  Correction epoch0 = lift(2);
  epoch0.epoch = 0;
  expect_refused(epoch0, "epoch 0 is not the identity");
  Correction other = lift(2);
  other.robot_id = 4;
  expect_refused(other, "robot 4");
  EXPECT_EQ(t.correction().sequence, 1u);
}

TEST(CorrectionTracker, ABadKeyframeIsAnError) {
  CorrectionTracker t(2);
  ASSERT_TRUE(t.add_keyframe(1, kFrame0, at(0, 0, 0)).ok());
  const Status twice = t.add_keyframe(1, kFrame0, at(1, 0, 0));
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message.find("keyframe 1 of robot 2: added twice"), std::string::npos) << twice.error().message;
  EXPECT_FALSE(t.add_keyframe(2, OdometryFrame{0, at(1, 0, 0)}, at(0, 0, 0)).ok());
  EXPECT_FALSE(t.add_keyframe(3, kFrame1, at(0, std::numeric_limits<double>::quiet_NaN(), 0)).ok());
  expect_pose(t.world_pose(1), at(0, 0, 0), "the first one stays");
  EXPECT_EQ(t.keyframes(), 1u);
}

TEST(CorrectionTracker, AnyArrivalOrderGivesTheSamePoses) {
  // Keyframes of three epochs and three corrections, delivered in every order a seeded shuffle makes.
  struct Kf {
    uint64_t id;
    OdometryFrame frame;
    Pose T;
  };
  std::vector<std::variant<Kf, Correction>> events;
  for (uint64_t i = 0; i < 12; ++i) {
    const OdometryFrame& f = i < 4 ? kFrame0 : i < 8 ? kFrame1 : kFrame2;
    events.emplace_back(Kf{i, f, yaw(3.0 * static_cast<double>(i), {static_cast<double>(i), 0.5, 0})});
    if (i == 5 || i == 9 || i == 11) {
      Correction c = lift(i);
      c.epoch = i == 5 ? 1 : 2;
      c.T_first_epoch = i == 5 ? kFrame1.T_first_epoch : kFrame2.T_first_epoch;
      c.T_world_epoch = yaw(static_cast<double>(i), {0, 0, 0.1 * static_cast<double>(i)});
      c.poses.clear();
      for (uint64_t k = 0; k + 2 <= i; ++k) c.poses.push_back({k, at(static_cast<double>(k), 1, static_cast<double>(i))});
      events.emplace_back(c);
    }
  }
  auto replay = [](const std::vector<std::variant<Kf, Correction>>& order) {
    CorrectionTracker t;
    for (const auto& e : order) {
      if (const Kf* k = std::get_if<Kf>(&e)) {
        EXPECT_TRUE(t.add_keyframe(k->id, k->frame, k->T).ok());
      } else {
        EXPECT_TRUE(t.accept(std::get<Correction>(e)).ok());
      }
    }
    return t;
  };
  const CorrectionTracker in_order = replay(events);
  EXPECT_EQ(in_order.correction().sequence, 11u);
  // Keyframe 10 is not listed by the last correction: it moves with frame 2.
  expect_pose(in_order.world_pose(10), yaw(11, {0, 0, 1.1}) * yaw(30, {10, 0.5, 0}), "unlisted, epoch 2");
  std::mt19937 rng(7);
  for (int round = 0; round < 20; ++round) {
    auto shuffled = events;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    const CorrectionTracker t = replay(shuffled);
    for (uint64_t i = 0; i < 12; ++i) {
      const Pose a = *in_order.world_pose(i), b = *t.world_pose(i);
      EXPECT_EQ(a.p, b.p) << "round " << round << " keyframe " << i;
      EXPECT_EQ(a.q.coeffs(), b.q.coeffs()) << "round " << round << " keyframe " << i;
    }
  }
}

TEST(NewestPerRobot, PicksEachRobotsHighestSequenceInArrivalOrder) {
  auto of = [](uint32_t robot, uint64_t seq) {
    Correction c;
    c.robot_id = robot;
    c.sequence = seq;
    return c;
  };
  EXPECT_TRUE(newest_per_robot({}).empty());
  // Robot 1: 3, 5, 4 (5 wins, index 2); robot 0: 7 (index 0); robot 2: 2 and 2 again (the last, index 5).
  const std::vector<Correction> batch{of(0, 7), of(1, 3), of(1, 5), of(1, 4), of(2, 2), of(2, 2)};
  EXPECT_EQ(newest_per_robot(batch), (std::vector<size_t>{0, 2, 5}));
}

TEST(NewestPerRobot, TheNewestAloneGivesTheTrackerTheSamePosesAsEveryCorrectionInTurn) {
  // Random batches of corrections for two robots, in a shuffled order: a tracker that accepts each in turn and
  // one that accepts only newest_per_robot()'s end with the same world pose for every keyframe.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5, 5);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Correction> batch;
    for (uint32_t robot = 0; robot < 2; ++robot) {
      for (uint64_t seq = 1; seq <= 4; ++seq) {
        Correction c;
        c.robot_id = robot;
        c.sequence = seq;
        c.T_world_epoch = yaw(u(rng) * 10, {u(rng), u(rng), u(rng)});
        for (uint64_t id = 0; id < 3; ++id) c.poses.push_back({id, yaw(u(rng) * 10, {u(rng), u(rng), u(rng)})});
        batch.push_back(c);
      }
    }
    std::shuffle(batch.begin(), batch.end(), rng);
    std::vector<CorrectionTracker> every{CorrectionTracker(0), CorrectionTracker(1)};
    std::vector<CorrectionTracker> newest = every;
    for (auto* trackers : {&every, &newest}) {
      for (uint32_t robot = 0; robot < 2; ++robot) {
        for (uint64_t id = 0; id < 5; ++id) ASSERT_TRUE((*trackers)[robot].add_keyframe(id, kFrame0, at(double(id), 0, 0)).ok());
      }
    }
    for (const Correction& c : batch) ASSERT_TRUE(every[c.robot_id].accept(c).ok());
    const std::vector<size_t> chosen = newest_per_robot(batch);
    ASSERT_EQ(chosen.size(), 2u);
    for (size_t i : chosen) ASSERT_TRUE(newest[batch[i].robot_id].accept(batch[i]).ok());
    for (uint32_t robot = 0; robot < 2; ++robot) {
      EXPECT_EQ(newest[robot].correction().sequence, 4u);
      for (uint64_t id = 0; id < 5; ++id) {  // 0-2 listed, 3 and 4 moved with their frame
        expect_pose(newest[robot].world_pose(id), *every[robot].world_pose(id), "trial " + std::to_string(trial));
      }
    }
  }
}

}  // namespace
}  // namespace slict
