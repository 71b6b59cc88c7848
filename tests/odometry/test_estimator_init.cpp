// The estimator's initialisation buffer (odometry/src/estimator.cpp): scans wait while a static start's
// IMU stays still, and never longer than init.max_still_duration by the lidar's clock, even when the IMU
// stops; every buffered scan is reported once, in order; a configured IMU white noise the still span
// contradicts is replaced by the measured one. And odometry.threads: the parallel stages' thread
// count, which leaves the result bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <thread>

#include "slict/mapping/surfel_map.hpp"
#include "slict/odometry/estimator.hpp"

namespace slict::odometry {
namespace {

const Time kT0 = Time::from_sec_nsec(1700000000, 0);

/// A 0.1 s sweep of a 10 x 8 x 4 m room seen from its middle, body at rest.
PointCloud room_sweep(Time start) {
  PointCloud c;
  c.stamp = start;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double az = 2 * M_PI * i / n, el = -0.4 + 0.8 * ((i * 7) % 16) / 15.0;
    const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    // Distance to the walls x = +-5, y = +-4, floor z = -1.5, ceiling z = 2.5.
    double t = 1e9;
    for (int k = 0; k < 3; ++k) {
      const double lo = k == 0 ? -5 : k == 1 ? -4 : -1.5, hi = k == 0 ? 5 : k == 1 ? 4 : 2.5;
      if (d[k] > 1e-9) t = std::min(t, hi / d[k]);
      if (d[k] < -1e-9) t = std::min(t, lo / d[k]);
    }
    Point p;
    p.x = static_cast<float>(t * d.x());
    p.y = static_cast<float>(t * d.y());
    p.z = static_cast<float>(t * d.z());
    p.dt_ns = static_cast<int32_t>(1e8 * i / n);
    c.points.push_back(p);
  }
  return c;
}

ScanBundle bundle(uint64_t k, double imu_until_s) {
  ScanBundle b;
  b.index = k;
  b.t_start = kT0 + Duration::milliseconds(static_cast<int64_t>(100 * k));
  b.t_end = b.t_start + Duration::milliseconds(100);
  b.points_body = room_sweep(b.t_start);
  for (int j = 0; j <= 20; ++j) {
    const Time t = b.t_start + Duration::milliseconds(5 * j);
    if ((t - kT0).seconds() > imu_until_s + 1e-9) break;
    ImuSample s;
    s.stamp = t;
    s.accel = Eigen::Vector3d(0, 0, 9.81);
    b.imu.push_back(s);
  }
  return b;
}

std::unique_ptr<Estimator> make_estimator(int threads = 0, const ImuNoise& noise = ImuNoise{}) {
  EstimatorOptions o;
  o.threads = threads;
  mapping::SurfelMapOptions m;
  auto e = Estimator::create(o, m, noise, 9.81);
  EXPECT_TRUE(e.ok());
  return e.ok() ? std::move(e).value() : nullptr;
}

TEST(EstimatorInit, AnImuThatStopsDuringTheStillSpanDoesNotKeepTheScansBuffered) {
  // 1 s of IMU at rest, then none: the scans are let go once the lidar's clock passes max_still_duration.
  auto e = make_estimator();
  ASSERT_NE(e, nullptr);
  const EstimatorOptions defaults;
  const size_t bundles = 80;
  size_t reports = 0, first_report_at = 0;
  for (uint64_t k = 0; k < bundles; ++k) {
    auto r = e->process(bundle(k, 1.0));
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    for (const ScanReport& s : *r) EXPECT_EQ(s.index, reports++);
    if (reports > 0 && first_report_at == 0) first_report_at = k;
  }
  auto rest = e->finish();
  ASSERT_TRUE(rest.ok());
  for (const ScanReport& s : *rest) EXPECT_EQ(s.index, reports++);
  EXPECT_EQ(reports, bundles);
  ASSERT_GT(first_report_at, 0u);
  EXPECT_LE(static_cast<double>(first_report_at) * 0.1, defaults.init.max_still_duration.seconds() + 0.1 + 1e-9);
  EXPECT_TRUE(e->statistics().initialized);
  EXPECT_TRUE(e->statistics().static_start);
}

TEST(EstimatorInit, AStillStartInitialisesAfterTheLongestSpanAndReportsEveryScanInOrder) {
  auto e = make_estimator();
  ASSERT_NE(e, nullptr);
  size_t reports = 0;
  for (uint64_t k = 0; k < 70; ++k) {
    auto r = e->process(bundle(k, 1e9));
    ASSERT_TRUE(r.ok());
    if (k < 49) {
      EXPECT_TRUE(r->empty()) << k;  // still: waiting for the 5 s span
    }
    for (const ScanReport& s : *r) EXPECT_EQ(s.index, reports++);
  }
  EXPECT_EQ(reports, 70u);
  EXPECT_NEAR(e->statistics().init_span_s, 5.0, 0.1);
  // An out-of-order bundle is an error, also while the scans are buffered.
  auto f = make_estimator();
  ASSERT_TRUE(f->process(bundle(0, 1e9)).ok());
  ASSERT_TRUE(f->process(bundle(1, 1e9)).ok());
  EXPECT_FALSE(f->process(bundle(0, 1e9)).ok());
}

TEST(EstimatorInit, AConfiguredWhiteNoiseBelowWhatTheImuAtRestShowsIsReplacedByTheMeasuredOne) {
  // 3 s at rest with the default densities as white noise, then the run goes on still. Configured as they
  // are, nothing changes; configured at a third of them, the estimator uses what the still span measured.
  const ImuNoise truth;
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  std::vector<ScanBundle> bundles;
  for (uint64_t k = 0; k < 40; ++k) {
    ScanBundle b = bundle(k, 1e9);
    for (ImuSample& s : b.imu) {
      s.gyro += truth.gyro_noise * std::sqrt(200.0) * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
      s.accel += truth.accel_noise * std::sqrt(200.0) * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    }
    bundles.push_back(std::move(b));
  }
  // Consecutive bundles share their boundary sample: give both the same (the first) reading.
  for (size_t k = 1; k < bundles.size(); ++k) bundles[k].imu.front() = bundles[k - 1].imu.back();
  const auto run = [&](const ImuNoise& configured) {
    auto e = make_estimator(0, configured);
    EXPECT_NE(e, nullptr);
    for (const ScanBundle& b : bundles) EXPECT_TRUE(e->process(b).ok());
    EXPECT_TRUE(e->finish().ok());
    return e->statistics();
  };
  // Both runs measure the same still span; only the low configuration is contradicted by it.
  const auto expect_measured = [&](const EstimatorStatistics& st, bool raised) {
    EXPECT_TRUE(st.static_start);
    EXPECT_EQ(st.gyro_noise_raised, raised);
    EXPECT_EQ(st.accel_noise_raised, raised);
    EXPECT_NEAR(st.gyro_noise_at_rest, truth.gyro_noise, 0.1 * truth.gyro_noise);
    EXPECT_NEAR(st.accel_noise_at_rest, truth.accel_noise, 0.1 * truth.accel_noise);
  };
  const EstimatorStatistics matched = run(truth);
  expect_measured(matched, false);
  EXPECT_EQ(matched.gyro_noise_used, truth.gyro_noise);
  EXPECT_EQ(matched.accel_noise_used, truth.accel_noise);
  ImuNoise third = truth;
  third.gyro_noise /= 3;
  third.accel_noise /= 3;
  const EstimatorStatistics low = run(third);
  expect_measured(low, true);
  EXPECT_EQ(low.gyro_noise_used, low.gyro_noise_at_rest);
  EXPECT_EQ(low.accel_noise_used, low.accel_noise_at_rest);
  // The still span was judged with the floored densities, so it is as long as the matched run's.
  EXPECT_NEAR(low.init_span_s, matched.init_span_s, 0.11);
}

TEST(EstimatorThreads, TheThreadCountBoundsTheParallelStagesAndLeavesTheResultBitForBit) {
  // odometry.threads: association and map updates run in an arena of that many threads; the trajectory
  // must not depend on it (those stages write disjoint slots).
  std::vector<std::vector<NavState>> runs;
  for (const int threads : {1, 2}) {
    auto e = make_estimator(threads);
    ASSERT_NE(e, nullptr);
    for (uint64_t k = 0; k < 70; ++k) ASSERT_TRUE(e->process(bundle(k, 1e9)).ok());
    ASSERT_TRUE(e->finish().ok());
    const EstimatorStatistics& st = e->statistics();
    EXPECT_GT(st.keyframes, 0u);
    EXPECT_GT(st.associations_per_depth.size(), 0u);
    EXPECT_EQ(st.threads, threads);
    EXPECT_GE(st.threads_used, 1);
    EXPECT_LE(st.threads_used, threads);
    runs.push_back(e->final_states());
  }
  ASSERT_EQ(runs[0].size(), runs[1].size());
  ASSERT_GT(runs[0].size(), 20u);
  for (size_t i = 0; i < runs[0].size(); ++i) {
    EXPECT_EQ(runs[0][i].p_world_body, runs[1][i].p_world_body) << i;
    EXPECT_EQ(runs[0][i].q_world_body.coeffs(), runs[1][i].q_world_body.coeffs()) << i;
  }
  // States forgotten as they come (the DDS component: it published them) change nothing of the estimate,
  // and the count of final states goes on.
  auto forgetting = make_estimator(1);
  ASSERT_NE(forgetting, nullptr);
  std::vector<NavState> taken;
  size_t latest = 0;
  for (uint64_t k = 0; k < 70; ++k) {
    ASSERT_TRUE(forgetting->process(bundle(k, 1e9)).ok());
    latest += forgetting->latest_states().size();
    taken.insert(taken.end(), forgetting->final_states().begin(), forgetting->final_states().end());
    forgetting->forget_states();
    EXPECT_TRUE(forgetting->final_states().empty() && forgetting->latest_states().empty());
    EXPECT_EQ(forgetting->final_state_count(), taken.size());
  }
  // A bundle that starts before the forgotten latest state ended is still refused.
  EXPECT_FALSE(forgetting->process(bundle(60, 1e9)).ok());
  ASSERT_TRUE(forgetting->finish().ok());
  taken.insert(taken.end(), forgetting->final_states().begin(), forgetting->final_states().end());
  EXPECT_EQ(latest, 70u);
  ASSERT_EQ(taken.size(), runs[0].size());
  for (size_t i = 0; i < taken.size(); ++i) EXPECT_EQ(taken[i].p_world_body, runs[0][i].p_world_body) << i;
  // 0: every core TBB offers.
  auto all = make_estimator(0);
  ASSERT_NE(all, nullptr);
  EXPECT_EQ(all->statistics().threads, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace
}  // namespace slict::odometry
