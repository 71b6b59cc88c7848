// The odometry front-end: deskew (eq. 6) throughput in points/s, serial and in parallel (TBB), IMU
// propagation over one 100 ms scan, and synchronisation throughput of two lidars and a 400 Hz IMU.
//   bench_frontend                              all
//   bench_frontend --benchmark_filter=Deskew    deskew only
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "slict/interfaces/lie.hpp"
#include "slict/odometry/deskew.hpp"
#include "slict/odometry/imu_propagation.hpp"
#include "slict/odometry/sync.hpp"

namespace {

using slict::Duration;
using slict::ImuSample;
using slict::Point;
using slict::PointCloud;
using slict::Time;
namespace odo = slict::odometry;

const Time kStart = Time::from_ns(1'700'000'000'000'000'000);
constexpr Duration kScan = Duration::milliseconds(100);

// IMU of a vehicle turning at 0.5 rad/s while accelerating, at `rate_hz`, from 10 ms before kStart.
std::vector<ImuSample> imu_samples(double rate_hz, Duration span) {
  std::vector<ImuSample> out;
  const Duration period = Duration::seconds(1.0 / rate_hz);
  for (Time t = kStart - Duration::milliseconds(10); t <= kStart + span + Duration::milliseconds(10); t += period) {
    ImuSample s;
    s.stamp = t;
    s.gyro = Eigen::Vector3d(0.01, -0.02, 0.5);
    s.accel = Eigen::Vector3d(0.8, 0.3, 9.81);
    out.push_back(s);
  }
  return out;
}

odo::NavState start_state() {
  odo::NavState x;
  x.stamp = kStart;
  x.v_world = Eigen::Vector3d(10.0, 0.0, 0.0);
  return x;
}

// A 100 ms sweep of `n` points in the body frame with times spread over the sweep.
PointCloud sweep(size_t n, std::mt19937& rng) {
  std::uniform_real_distribution<float> coord(-40.0f, 40.0f);
  PointCloud cloud;
  cloud.stamp = kStart;
  cloud.points.resize(n);
  for (size_t i = 0; i < n; ++i) {
    Point& p = cloud.points[i];
    p.x = coord(rng);
    p.y = coord(rng);
    p.z = coord(rng) * 0.05f;
    p.dt_ns = static_cast<int32_t>(kScan.ns() * static_cast<int64_t>(i) / static_cast<int64_t>(n));
  }
  return cloud;
}

odo::PoseTrajectory propagated_poses() {
  const std::vector<ImuSample> imu = imu_samples(400.0, kScan);
  auto prop = odo::propagate_forward(start_state(), imu, kStart + kScan, odo::PropagationOptions());
  return prop.ok() ? prop->T_world_body : odo::PoseTrajectory();
}

// Arg 0: points; arg 1: 1 = parallel, 0 = serial.
void BM_DeskewToWorld(benchmark::State& state) {
  std::mt19937 rng(7);
  const PointCloud cloud = sweep(static_cast<size_t>(state.range(0)), rng);
  const odo::PoseTrajectory poses = propagated_poses();
  odo::DeskewOptions options;
  options.parallel_min_points = state.range(1) != 0 ? 1 : 1'000'000'000;
  for (auto _ : state) {
    auto out = odo::deskew_to_world(cloud, poses, options);
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_DeskewToWorld)->Args({30'000, 0})->Args({30'000, 1})->Args({130'000, 0})->Args({130'000, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DeskewToReference(benchmark::State& state) {
  std::mt19937 rng(7);
  const PointCloud cloud = sweep(static_cast<size_t>(state.range(0)), rng);
  const odo::PoseTrajectory poses = propagated_poses();
  for (auto _ : state) {
    auto out = odo::deskew_to_reference(cloud, poses, kStart + kScan, odo::DeskewOptions());
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_DeskewToReference)->Arg(130'000)->Unit(benchmark::kMillisecond)->UseRealTime();

// One 100 ms scan of propagation at the IMU rate `arg`.
void BM_PropagateScan(benchmark::State& state) {
  const std::vector<ImuSample> imu = imu_samples(static_cast<double>(state.range(0)), kScan);
  const odo::NavState x0 = start_state();
  for (auto _ : state) {
    auto prop = odo::propagate_forward(x0, imu, kStart + kScan, odo::PropagationOptions());
    benchmark::DoNotOptimize(prop);
  }
}
BENCHMARK(BM_PropagateScan)->Arg(100)->Arg(400)->Unit(benchmark::kMicrosecond);

// 2 s of a 10 Hz primary (arg points per scan) and a 20 Hz secondary (a third of them) with a 400 Hz IMU,
// fed in arrival order and drained into bundles. Items: points.
void BM_SyncTwoLidars(benchmark::State& state) {
  std::mt19937 rng(11);
  const auto n = static_cast<size_t>(state.range(0));
  std::vector<PointCloud> primary, secondary;
  for (int k = 0; k < 20; ++k) {
    PointCloud c = sweep(n, rng);
    c.stamp = kStart + kScan * k;
    primary.push_back(c);
  }
  for (int k = 0; k < 40; ++k) {
    PointCloud c = sweep(n / 3, rng);
    for (Point& p : c.points) p.dt_ns /= 2;
    c.stamp = kStart + Duration::milliseconds(50) * k + Duration::milliseconds(13);
    secondary.push_back(c);
  }
  const std::vector<ImuSample> imu = imu_samples(400.0, Duration::seconds(2.2));
  odo::SyncOptions options;
  options.lidars.resize(2);
  options.lidars[1].sweep_period = Duration::milliseconds(50);
  options.lidars[1].T_body_lidar = slict::Pose(slict::lie::exp_quat(Eigen::Vector3d(0.1, 0.2, 1.5)), Eigen::Vector3d(0.3, 0, 0.2));
  size_t points = 0;
  for (auto _ : state) {
    auto sync = odo::Synchronizer::create(options);
    if (!sync.ok()) {
      state.SkipWithError("sync options");
      return;
    }
    size_t imu_next = 0, bundled = 0;
    for (int k = 0; k < 40; ++k) {
      const Time arrival = kStart + Duration::milliseconds(50) * (k + 1) + Duration::milliseconds(13);
      while (imu_next < imu.size() && imu[imu_next].stamp <= arrival) sync->add_imu(imu[imu_next++]);
      (void)sync->add_lidar(1, secondary[static_cast<size_t>(k)]);
      if (k % 2 == 1) (void)sync->add_lidar(0, primary[static_cast<size_t>(k / 2)]);
      while (auto b = sync->next_bundle()) bundled += b->points_body.size();
    }
    sync->finish();
    while (auto b = sync->next_bundle()) bundled += b->points_body.size();
    benchmark::DoNotOptimize(bundled);
    points = bundled;
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(points));
  state.counters["bundled_points"] = static_cast<double>(points);
}
BENCHMARK(BM_SyncTwoLidars)->Arg(30'000)->Arg(130'000)->Unit(benchmark::kMillisecond);

}  // namespace
