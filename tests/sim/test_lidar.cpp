// Lidar returns lie on the true surfaces when moved by the true trajectory at their own time stamps
// and through the extrinsic; the scan patterns are what they claim.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "sim_test_util.hpp"

namespace slict::sim {
namespace {

using testing::create;
using testing::point_distances;
using testing::short_scenario;

struct DistanceSummary {
  size_t n = 0;
  double max = 0, rms = 0;
  double fraction_above(double limit, const std::vector<double>& d) const {
    return static_cast<double>(std::count_if(d.begin(), d.end(), [&](double x) { return x > limit; })) /
           static_cast<double>(std::max<size_t>(1, d.size()));
  }
};

DistanceSummary summarise(const std::vector<double>& d) {
  DistanceSummary s;
  s.n = d.size();
  double sum2 = 0;
  for (double x : d) {
    s.max = std::max(s.max, x);
    sum2 += x * x;
  }
  s.rms = d.empty() ? 0 : std::sqrt(sum2 / static_cast<double>(d.size()));
  return s;
}

/// Every point of the given sweeps of every lidar, moved by the true pose at its own time (or, when
/// per_point_time is false, at the sweep start).
std::vector<double> sweep_distances(const Simulation& sim, std::vector<int64_t> sweeps = {0, 3, 7, 30},
                                    bool per_point_time = true) {
  std::vector<double> all;
  for (size_t l = 0; l < sim.scenario().sensors.lidars.size(); ++l) {
    const SimLidarOptions& lidar = sim.scenario().sensors.lidars[l];
    for (int64_t k : sweeps) {
      const SimSweep sweep = sim.sweep(l, k);
      const Time start = sweep.start_true;
      auto pose_at = [&](Time t) { return sim.trajectory().pose(per_point_time ? t : start); };
      const auto d = point_distances(sim.world(), sweep.cloud, lidar, pose_at);
      all.insert(all.end(), d.begin(), d.end());
    }
  }
  return all;
}

/// A scenario with two lidars of different kinds, clocks and extrinsics, moving from t = 1 s.
ScenarioOptions two_lidar_scenario(const std::string& name, bool noise_free) {
  ScenarioOptions s = short_scenario(name, 4.0, noise_free);
  s.trajectory.still_time = Duration::seconds(0.2);
  SimLidarOptions second = vertical_lidar(s.sensors.lidars[0]);
  second.time_offset = Duration::milliseconds(13);
  s.sensors.lidars.push_back(second);
  SimLidarOptions rosette = s.sensors.lidars[0];
  rosette.topic = "/lidar2/points";
  rosette.model = LidarModel::kRosette;
  rosette.T_body_lidar = Pose(quaternion_from_ypr(0.3, 0.2, -0.1), Eigen::Vector3d(0.2, -0.1, 0.05));
  rosette.time_offset = Duration::milliseconds(-7);
  rosette.point_rate = 50000;
  s.sensors.lidars.push_back(rosette);
  return s;
}

TEST(SimLidar, NoiseFreePointsLieOnTheSurfaces) {
  for (const std::string& name : scenario_names()) {
    SCOPED_TRACE(name);
    auto sim = create(two_lidar_scenario(name, true));
    ASSERT_NE(sim, nullptr);
    const auto d = sweep_distances(*sim);
    const DistanceSummary s = summarise(d);
    EXPECT_GT(s.n, 50000U);
    // float32 coordinates at up to 100 m: a few micrometres.
    EXPECT_LT(s.max, 1e-4);
  }
}

TEST(SimLidar, NoisyPointsLieWithinTheRangeNoise) {
  for (const std::string name : {"urban_loop", "forest"}) {
    SCOPED_TRACE(name);
    const ScenarioOptions s = two_lidar_scenario(name, false);
    auto sim = create(s);
    ASSERT_NE(sim, nullptr);
    const double sigma = s.sensors.lidars[0].range_noise;
    const auto d = sweep_distances(*sim);
    const DistanceSummary sum = summarise(d);
    // A point moved by noise n along its beam is at most |n| from the surface it came from.
    EXPECT_LT(sum.max, 6.0 * sigma);
    EXPECT_LT(sum.fraction_above(3.0 * sigma, d), 0.003);
    EXPECT_LT(sum.rms, 1.05 * sigma);
    EXPECT_GT(sum.rms, 0.3 * sigma);  // the noise is there
  }
}

TEST(SimLidar, IgnoringPerPointTimeMovesPointsOffTheSurfaces) {
  // The same check with the sweep-start pose for every point fails on a fast drone: the test
  // above depends on each point's own time.
  auto sim = create(two_lidar_scenario("aggressive", true));
  ASSERT_NE(sim, nullptr);
  const auto d = sweep_distances(*sim, {30, 33}, false);
  EXPECT_GT(summarise(d).fraction_above(0.05, d), 0.2);
}

TEST(SimLidar, SpinningPatternCoversItsFieldOfView) {
  SimLidarOptions o;
  const auto beams = sweep_beams(o, 0);
  ASSERT_EQ(beams.size(), 16U * 1024U);
  std::set<uint16_t> rings;
  double lo = 1e9, hi = -1e9;
  for (size_t i = 0; i < beams.size(); ++i) {
    const double el = std::asin(beams[i].direction.z()) * 180.0 / std::numbers::pi;
    lo = std::min(lo, el);
    hi = std::max(hi, el);
    rings.insert(beams[i].ring);
    if (i > 0) {
      ASSERT_GE(beams[i].dt_ns, beams[i - 1].dt_ns);
    }
  }
  EXPECT_EQ(rings.size(), 16U);
  EXPECT_NEAR(lo, -16.6, 1e-9);
  EXPECT_NEAR(hi, 16.6, 1e-9);
  EXPECT_EQ(beams.front().dt_ns, 0);
  EXPECT_LT(beams.back().dt_ns, o.sweep_period().ns());
  // Counter-clockwise: a quarter of the sweep in, the beams point along +y.
  const Beam& quarter = beams[256 * 16];
  EXPECT_NEAR(quarter.direction.y() / std::hypot(quarter.direction.x(), quarter.direction.y()), 1.0, 1e-12);
  EXPECT_EQ(quarter.dt_ns, o.sweep_period().ns() / 4);
}

TEST(SimLidar, RosetteIsNonRepetitiveAndStaysInsideItsCircle) {
  SimLidarOptions o;
  o.model = LidarModel::kRosette;
  const auto a = sweep_beams(o, 0), b = sweep_beams(o, 1);
  ASSERT_EQ(a.size(), 10000U);
  const double half_fov = 0.5 * o.rosette_fov_deg * std::numbers::pi / 180.0;
  double max_angle = 0, moved = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    max_angle = std::max(max_angle, std::acos(std::clamp(a[i].direction.x(), -1.0, 1.0)));
    moved += (a[i].direction - b[i].direction).norm();
  }
  EXPECT_LE(max_angle, half_fov + 1e-12);
  EXPECT_GT(max_angle, 0.99 * half_fov);
  EXPECT_GT(moved / static_cast<double>(a.size()), 1e-3);  // the next frame traces other directions
  // Coverage grows with integration time: cells of 1 degree hit by 1 frame vs 5 frames.
  auto coverage = [&](int frames) {
    std::set<std::pair<int, int>> cells;
    for (int f = 0; f < frames; ++f) {
      for (const Beam& beam : sweep_beams(o, f)) {
        cells.insert({static_cast<int>(std::floor(std::atan2(beam.direction.y(), beam.direction.x()) * 180 / std::numbers::pi)),
                      static_cast<int>(std::floor(std::asin(beam.direction.z()) * 180 / std::numbers::pi))});
      }
    }
    return cells.size();
  };
  EXPECT_GT(coverage(5), coverage(1) + coverage(1) / 10);
}

TEST(SimLidar, DropoutsAndRangeLimitsAreCounted) {
  ScenarioOptions s = short_scenario("urban_loop", 2.0, false);
  s.sensors.lidars[0].dropout = 0.2;
  s.sensors.lidars[0].max_range = 30.0;
  auto sim = create(s);
  ASSERT_NE(sim, nullptr);
  const SimSweep sweep = sim->sweep(0, 0);
  EXPECT_EQ(sweep.cloud.size() + sweep.no_return + sweep.out_of_range + sweep.dropped, sweep.beams);
  const double returns = static_cast<double>(sweep.cloud.size() + sweep.dropped + sweep.out_of_range);
  EXPECT_NEAR(static_cast<double>(sweep.dropped) / returns, 0.2, 0.02);
  for (const Point& p : sweep.cloud.points) {
    ASSERT_LE(p.xyz_d().norm(), 30.0 + 1e-4);
    ASSERT_GE(p.xyz_d().norm(), 0.5 - 1e-4);
  }
}

}  // namespace
}  // namespace slict::sim
