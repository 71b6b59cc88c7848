// Several robots in one world (slict_sim --robots): one world layout, one world frame for every robot's
// ground truth, different starts on the same route, different motion and noise seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "sim_test_util.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/interfaces/trajectory_io.hpp"
#include "slict/sim/cli.hpp"

namespace slict::sim {
namespace {

using testing::create;
using testing::short_scenario;

/// The smallest distance in x-y from p to the positions of `traj` sampled every 0.05 s over [t0, t1].
double distance_to_route(const Eigen::Vector3d& p, const Trajectory& traj, Time t0, Time t1) {
  double best = std::numeric_limits<double>::infinity();
  for (Time t = t0; t <= t1; t = t + Duration::milliseconds(50)) {
    best = std::min(best, (traj.pose(t).p - p).head<2>().norm());
  }
  return best;
}

TEST(SimFleet, RobotsShareTheWorldAndDriveTheFirstRobotsRouteFromOtherStarts) {
  const ScenarioOptions base = short_scenario("urban_loop", 20.0, false);
  auto fleet = fleet_scenarios(base, 3, 15.0);
  ASSERT_TRUE(fleet.ok()) << fleet.error().to_string();
  ASSERT_EQ(fleet->size(), 3U);
  std::vector<std::unique_ptr<Simulation>> sims;
  for (const ScenarioOptions& s : *fleet) sims.push_back(create(s));
  ASSERT_TRUE(sims[0] && sims[1] && sims[2]);
  // One world: the same surfaces, and a ray from anywhere hits the same surface at the same range.
  for (size_t r = 1; r < sims.size(); ++r) {
    EXPECT_EQ(sims[r]->world_seed(), sims[0]->world_seed());
    EXPECT_NE(sims[r]->seed(), sims[0]->seed());
    ASSERT_EQ(sims[r]->world().size(), sims[0]->world().size());
    for (int k = 0; k < 50; ++k) {
      Ray ray;
      ray.origin = Eigen::Vector3d(-20.0 + 2.0 * k, 3.0, 1.5);
      ray.direction = Eigen::Vector3d(std::cos(0.7 * k), std::sin(0.7 * k), -0.05).normalized();
      const auto a = sims[0]->world().cast(ray), b = sims[r]->world().cast(ray);
      ASSERT_EQ(a.has_value(), b.has_value()) << k;
      if (a) {
        EXPECT_EQ(a->t, b->t) << k;
      }
    }
  }
  // Robot 0 does a full lap of the ~330 m loop in 50 s: the other robots' whole 20 s lie on its route.
  ScenarioOptions lap = base;
  lap.duration = Duration::seconds(60.0);
  const auto reference = create(lap);
  ASSERT_TRUE(reference);
  const Time t0 = reference->start(), t1 = reference->end();
  for (size_t r = 1; r < sims.size(); ++r) {
    SCOPED_TRACE("robot " + std::to_string(r));
    const Trajectory& traj = sims[r]->trajectory();
    const Eigen::Vector3d start = traj.pose(sims[r]->start()).p;
    const Eigen::Vector3d start0 = sims[0]->trajectory().pose(sims[0]->start()).p;
    // 15 m per robot back along the route (the straight distance is at most the path's).
    const double gap = (start - start0).head<2>().norm();
    EXPECT_LE(gap, 15.0 * static_cast<double>(r) + 0.1);
    EXPECT_GE(gap, 10.0 * static_cast<double>(r));
    double worst = 0;
    for (Time t = sims[r]->start(); t <= sims[r]->end(); t = t + Duration::milliseconds(500)) {
      worst = std::max(worst, distance_to_route(traj.pose(t).p, reference->trajectory(), t0, t1));
    }
    std::printf("robot %zu: starts %.2f m from robot 0, at most %.3f m off robot 0's route\n", r, gap, worst);
    EXPECT_LT(worst, 0.5);
  }
  // Different noise: the first IMU samples (all at rest) differ between robots.
  const auto imu0 = sims[0]->imu(), imu1 = sims[1]->imu();
  ASSERT_FALSE(imu0.empty());
  EXPECT_NE(imu0[0].measured.accel, imu1[0].measured.accel);
}

TEST(SimFleet, BadFleetsAreRefusedWithTheirReason) {
  const ScenarioOptions base = short_scenario("urban_loop", 5.0, false);
  auto none = fleet_scenarios(base, 0, 15.0);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("robots"), std::string::npos);
  auto spacing = fleet_scenarios(base, 2, -1.0);
  ASSERT_FALSE(spacing.ok());
  EXPECT_NE(spacing.error().message.find("spacing"), std::string::npos);
  // The corridor's route is open: there is no "back along the route" to start from.
  auto corridor = fleet_scenarios(short_scenario("corridor", 5.0, false), 2, 15.0);
  ASSERT_TRUE(corridor.ok());
  auto sim = Simulation::create((*corridor)[1]);
  ASSERT_FALSE(sim.ok());
  EXPECT_NE(sim.error().message.find("trajectory.start_offset"), std::string::npos) << sim.error().message;
}

TEST(SimFleet, StartOffsetStartsTheSameLoopElsewhere) {
  // Starting 40 m back along the loop puts the robot elsewhere; another offset, another start.
  ScenarioOptions a = short_scenario("urban_loop", 10.0, true);
  ScenarioOptions b = a;
  auto probe = create(a);
  ASSERT_TRUE(probe);
  b.trajectory.start_offset = -40.0;
  ScenarioOptions c = a;
  c.trajectory.start_offset = -40.0 + 5000.0;  // not a whole number of laps of the ~330 m loop
  const auto sb = create(b), sc = create(c);
  ASSERT_TRUE(sb && sc);
  const Eigen::Vector3d p0 = probe->trajectory().pose(probe->start()).p;
  const Eigen::Vector3d pb = sb->trajectory().pose(sb->start()).p;
  EXPECT_GT((pb - p0).head<2>().norm(), 20.0);
  EXPECT_GT((sc->trajectory().pose(sc->start()).p - pb).head<2>().norm(), 1.0);
}

int run(const std::string& args, std::string& output) { return testing::run_sim_binary(args, output); }

TEST(SimFleet, TheBinaryWritesOneSequencePerRobotInOneWorldFrame) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(SLICT_TEST_TMP_DIR) / "sim_fleet";
  fs::remove_all(dir);
  std::string out;
  ASSERT_EQ(run("--robots 2 --duration 3 --quiet --out " + dir.string(), out), 0) << out;
  std::vector<std::vector<StampedPose>> gt;
  for (int r = 0; r < 2; ++r) {
    const fs::path robot = dir / ("robot" + std::to_string(r));
    for (const char* f : {"sequence.bag", "sequence.gt.tum", "sequence.calib.yaml", "sequence.scenario.yaml"}) {
      EXPECT_TRUE(fs::exists(robot / f)) << robot / f;
    }
    auto t = read_trajectory((robot / "sequence.gt.tum").string(), TrajectoryFormat::kTum);
    ASSERT_TRUE(t.ok()) << t.error().to_string();
    gt.push_back(*t);
    // The scenario file rebuilds the robot's run: its world seed is the fleet's.
    ScenarioOptions s;
    ASSERT_TRUE(load_options_from_file((robot / "sequence.scenario.yaml").string(), s).ok());
    EXPECT_EQ(s.world_seed, 1);
    EXPECT_EQ(s.seed, 1 + r);
  }
  // Ground truth in the world frame: robot 1 starts 10-15 m from robot 0, at the same clock.
  ASSERT_FALSE(gt[0].empty() || gt[1].empty());
  EXPECT_EQ(gt[0].front().stamp, gt[1].front().stamp);
  const double gap = (gt[1].front().pose.p - gt[0].front().pose.p).head<2>().norm();
  EXPECT_GT(gap, 10.0);
  EXPECT_LT(gap, 15.1);
  out.clear();
  EXPECT_NE(run("--robots 2 --duration 3 --quiet", out), 0);
  EXPECT_NE(out.find("--robots: needs --out"), std::string::npos) << out;
  out.clear();
  EXPECT_NE(run("--robots 2 --duration 3 --quiet --out " + dir.string() + " --gt x.tum", out), 0);
  EXPECT_NE(out.find("--gt"), std::string::npos) << out;
}

}  // namespace
}  // namespace slict::sim
