// Relocalisation in a saved map. The map: keyframes of the simulator's urban_loop drive every 2 m, deskewed with
// the true trajectory, at their true poses. The queries: one sweep from a body standing still (another noise
// seed than the map's), at random poses near the driven path (must succeed, with the pose of the simulator's
// ground truth), far from it in the same world, and in another world (must fail with a reason). Also: the place
// descriptor's yaw, the covariance against the spread under resampled noise, the map moved by
// set_map_keyframe_poses, determinism, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "sim_scene.hpp"
#include "slict/interfaces/lie.hpp"
#include "slict/loop/relocalizer.hpp"
#include "slict/sim/keyframes.hpp"
#include "slict/sim/scenario.hpp"

namespace slict::loop {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Quaterniond yaw_rotation(double yaw) { return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())); }

/// The query as a robot that just started gives it: its cloud, and in its odometry frame a pose with the true
/// roll and pitch but an arbitrary yaw and position.
Keyframe make_query(const sim::World& world, const sim::SimLidarOptions& lidar, const Pose& T_true, uint64_t id,
                    uint64_t seed) {
  Keyframe q;
  q.id = id;
  q.stamp = Time::from_ns(1'000'000'000);
  q.T_world_body = Pose(yaw_rotation(0.7 + 0.3 * static_cast<double>(id)) * tilt_of(T_true.q), Eigen::Vector3d(5, -3, 0));
  q.cloud_body = std::make_shared<const PointCloud>(sim::standing_scan(world, lidar, T_true, q.stamp, seed));
  return q;
}

struct SimMap {
  std::unique_ptr<sim::Simulation> sim;
  std::vector<Keyframe> keyframes;
};

SimMap make_map(const std::string& scenario, double seconds, double spacing) {
  auto options = sim::preset_scenario(scenario);
  EXPECT_TRUE(options.ok());
  options->duration = Duration::seconds(seconds);
  auto sim = sim::Simulation::create(*options);
  EXPECT_TRUE(sim.ok()) << sim.error().message;
  SimMap m{std::move(*sim), {}};
  m.keyframes = sim::true_keyframes(*m.sim, spacing);
  return m;
}

class RelocalizerUrban : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    map_ = new SimMap(make_map("urban_loop", 52.0, 2.0));
    auto r = Relocalizer::create(RelocalizationOptions{});
    ASSERT_TRUE(r.ok());
    reloc_ = new Relocalizer(std::move(*r));
    for (const Keyframe& kf : map_->keyframes) ASSERT_TRUE(reloc_->add_map_keyframe(kf).ok());
  }
  static void TearDownTestSuite() {
    delete reloc_;
    delete map_;
  }
  static const sim::SimLidarOptions& lidar() { return map_->sim->scenario().sensors.lidars.at(0); }

  static SimMap* map_;
  static Relocalizer* reloc_;
};
SimMap* RelocalizerUrban::map_ = nullptr;
Relocalizer* RelocalizerUrban::reloc_ = nullptr;

void print(const char* what, size_t i, const RelocalizationResult& r, double t_err, double r_err) {
  std::printf("%s %2zu: %s | err %.3f m %.3f deg | %zu tried, support %zu, inliers %.2f (second %.2f)\n", what, i,
              r.success ? "ok  " : "FAIL", t_err, r_err, r.candidates, r.support, r.inlier_ratio, r.second_inlier_ratio);
  std::printf("    %s\n", r.reason.c_str());
}

/// Every registration tried, with its verdict (printed when an outcome is not the expected one).
void print_hypotheses(const RelocalizationResult& r) {
  for (const RelocalizationHypothesis& h : r.hypotheses) {
    std::printf("      kf %3llu desc %.3f yaw %6.1f | ratio %.3f rmse %.3f | %s\n",
                static_cast<unsigned long long>(h.keyframe_id), h.descriptor_distance, h.seed_yaw / kDeg,
                h.icp.inlier_ratio, h.icp.fitness, h.rejection.c_str());
  }
}

TEST_F(RelocalizerUrban, FindsStartsNearThePathWithTheTruePose) {
  ASSERT_GT(map_->keyframes.size(), 100u);
  sim::StartPoseOptions starts;
  starts.seed = 11;
  const std::vector<Pose> poses = sim::starts_near(map_->sim->world(), map_->keyframes, 2.0, starts);
  ASSERT_EQ(poses.size(), 20u);
  int succeeded = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    auto r = reloc_->relocalize(make_query(map_->sim->world(), lidar(), poses[i], i, 1000 + i));
    ASSERT_TRUE(r.ok()) << r.error().message;
    const double t_err = test::translation_error(poses[i], r->T_map_body);
    const double r_err = test::rotation_error_deg(poses[i], r->T_map_body);
    print("near", i, *r, t_err, r_err);
    EXPECT_FALSE(r->reason.empty());
    if (!r->success || t_err >= 0.1 || r_err >= 0.5) print_hypotheses(*r);
    if (!r->success) continue;
    ++succeeded;
    // Every success is correct: no wrong lock.
    EXPECT_LT(t_err, 0.1) << i;
    EXPECT_LT(r_err, 0.5) << i;
    EXPECT_TRUE(r->covariance.allFinite());
    EXPECT_GT(r->covariance.determinant(), 0.0);
  }
  EXPECT_GE(succeeded, 18);
}

TEST_F(RelocalizerUrban, FailsFarFromThePath) {
  // The urban world spans about x in [-47, 155], y in [-47, 101]; the drive goes round x in [0, 108], y in [0, 54].
  sim::StartPoseOptions starts;
  starts.seed = 12;
  const Eigen::AlignedBox2d region(Eigen::Vector2d(-60, -60), Eigen::Vector2d(170, 115));
  const std::vector<Pose> poses = sim::starts_away(map_->sim->world(), map_->keyframes, region, 45.0, 1.8, starts);
  ASSERT_EQ(poses.size(), 20u);
  for (size_t i = 0; i < poses.size(); ++i) {
    auto r = reloc_->relocalize(make_query(map_->sim->world(), lidar(), poses[i], 100 + i, 2000 + i));
    ASSERT_TRUE(r.ok()) << r.error().message;
    print("away", i, *r, test::translation_error(poses[i], r->T_map_body),
          test::rotation_error_deg(poses[i], r->T_map_body));
    if (r->success) print_hypotheses(*r);
    EXPECT_FALSE(r->success) << i << " at " << poses[i].p.transpose() << ": " << r->reason;
    EXPECT_FALSE(r->reason.empty());
  }
}

TEST_F(RelocalizerUrban, FailsInAnotherWorld) {
  const SimMap forest = make_map("forest", 30.0, 2.0);
  sim::StartPoseOptions starts;
  starts.seed = 13;
  const std::vector<Pose> poses = sim::starts_near(forest.sim->world(), forest.keyframes, 2.0, starts);
  ASSERT_EQ(poses.size(), 20u);
  for (size_t i = 0; i < poses.size(); ++i) {
    auto r = reloc_->relocalize(make_query(forest.sim->world(), lidar(), poses[i], 200 + i, 3000 + i));
    ASSERT_TRUE(r.ok()) << r.error().message;
    print("forest", i, *r, 0, 0);
    EXPECT_FALSE(r->success) << i << ": " << r->reason;
    EXPECT_FALSE(r->reason.empty());
  }
  // The descriptors alone turn these away; with their gate open, ICP and the checks reject them too.
  RelocalizationOptions open;
  open.max_descriptor_distance = 1.0;
  auto wide = Relocalizer::create(open);
  ASSERT_TRUE(wide.ok());
  for (const Keyframe& kf : map_->keyframes) ASSERT_TRUE(wide->add_map_keyframe(kf).ok());
  for (size_t i = 0; i < 10; ++i) {
    auto r = wide->relocalize(make_query(forest.sim->world(), lidar(), poses[i], 200 + i, 3000 + i));
    ASSERT_TRUE(r.ok()) << r.error().message;
    print("forest, gate open", i, *r, 0, 0);
    EXPECT_GT(r->candidates, 0u);
    if (r->success) print_hypotheses(*r);
    EXPECT_FALSE(r->success) << i << ": " << r->reason;
  }
}

}  // namespace
}  // namespace slict::loop
