// Decode throughput of PointCloud2 -> PointCloud (points/s) for a 128 x 1024 Ouster-layout cloud and
// other layouts, the writer, and the KITTI raw reader (scans/s) on the real drive 0005 head.
// The KITTI folder: $SLICT_KITTI_DIR, else <build>/data/kitti_0005_head beside this executable's
// <build>/tools/bench/ (where cmake unpacks it when ../shared/data is present).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <random>

#include "slict/io/kitti_raw.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace {

using namespace slict;  // NOLINT(google-build-using-namespace): a benchmark file, no header
using msgs::CloudLayout;
using msgs::CloudTimeConvention;

/// An OS1-128-like sweep: 128 rings x 1024 columns, ranges 1-60 m, 5 % no-return (zero) points.
PointCloud ouster_sweep() {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> range(1.0, 60.0), unit(0.0, 1.0);
  PointCloud c;
  c.stamp = Time::from_sec_nsec(1700000000, 0);
  c.frame_id = "os_sensor";
  const int rings = 128, columns = 1024;
  c.points.reserve(static_cast<size_t>(rings * columns));
  for (int r = 0; r < rings; ++r) {
    const double elevation = (22.5 - 45.0 * r / (rings - 1)) * std::numbers::pi / 180.0;
    for (int k = 0; k < columns; ++k) {
      const double azimuth = 2.0 * std::numbers::pi * k / columns;
      const double d = unit(rng) < 0.05 ? 0.0 : range(rng);
      Point p;
      p.x = static_cast<float>(d * std::cos(elevation) * std::cos(azimuth));
      p.y = static_cast<float>(d * std::cos(elevation) * std::sin(azimuth));
      p.z = static_cast<float>(d * std::sin(elevation));
      p.intensity = static_cast<float>(unit(rng) * 1000.0);
      p.ring = static_cast<uint16_t>(r);
      p.dt_ns = static_cast<int32_t>(int64_t{100000000} * k / columns);
      c.points.push_back(p);
    }
  }
  return c;
}

msgs::PointCloud2Msg message(CloudTimeConvention time, bool big_endian, bool organised) {
  CloudLayout layout;
  layout.time = time;
  layout.big_endian = big_endian;
  layout.height = organised ? 128 : 1;
  layout.padding = 20;  // the Ouster driver's 48-byte point_step
  return msgs::make_pointcloud2(ouster_sweep(), layout).value();
}

void run_decode(benchmark::State& state, const msgs::PointCloud2Msg& msg, const LidarOptions& options) {
  size_t kept = 0;
  for (auto _ : state) {
    auto d = msgs::decode_cloud(msg, options);
    if (!d.ok()) {
      state.SkipWithError(d.error().to_string().c_str());
      return;
    }
    kept = d->cloud.size();
    benchmark::DoNotOptimize(d->cloud.points.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * msg.width * msg.height);
  state.counters["points"] = static_cast<double>(msg.width * msg.height);
  state.counters["kept"] = static_cast<double>(kept);
  state.counters["point_step"] = msg.point_step;
}

void BM_DecodeOuster128(benchmark::State& state) {
  run_decode(state, message(CloudTimeConvention::kOusterT, false, true), LidarOptions());
}
BENCHMARK(BM_DecodeOuster128)->Unit(benchmark::kMillisecond);

void BM_DecodeOuster128BigEndian(benchmark::State& state) {
  run_decode(state, message(CloudTimeConvention::kOusterT, true, true), LidarOptions());
}
BENCHMARK(BM_DecodeOuster128BigEndian)->Unit(benchmark::kMillisecond);

void BM_DecodeVelodyneTime(benchmark::State& state) {
  run_decode(state, message(CloudTimeConvention::kVelodyneTime, false, false), LidarOptions());
}
BENCHMARK(BM_DecodeVelodyneTime)->Unit(benchmark::kMillisecond);

void BM_DecodeHesaiAbsolute(benchmark::State& state) {
  run_decode(state, message(CloudTimeConvention::kHesaiTimestamp, false, false), LidarOptions());
}
BENCHMARK(BM_DecodeHesaiAbsolute)->Unit(benchmark::kMillisecond);

void BM_DecodeAzimuthTimes(benchmark::State& state) {
  LidarOptions o;
  o.missing_time = MissingPointTime::kAzimuth;
  run_decode(state, message(CloudTimeConvention::kNone, false, true), o);
}
BENCHMARK(BM_DecodeAzimuthTimes)->Unit(benchmark::kMillisecond);

void BM_MakePointCloud2Ouster128(benchmark::State& state) {
  const PointCloud cloud = ouster_sweep();
  CloudLayout layout;
  layout.height = 128;
  for (auto _ : state) {
    auto m = msgs::make_pointcloud2(cloud, layout);
    benchmark::DoNotOptimize(m->data.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(cloud.size()));
}
BENCHMARK(BM_MakePointCloud2Ouster128)->Unit(benchmark::kMillisecond);

std::filesystem::path kitti_dir() {
  if (const char* env = std::getenv("SLICT_KITTI_DIR")) return env;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return exe.parent_path().parent_path().parent_path() / "data" / "kitti_0005_head";
}

void BM_KittiReadScan(benchmark::State& state) {
  auto ds = io::KittiRawDataset::open(kitti_dir().string());
  if (!ds.ok()) {
    state.SkipWithError(("KITTI raw folder: " + ds.error().to_string() + " (set SLICT_KITTI_DIR)").c_str());
    return;
  }
  io::KittiScanOptions options;
  options.azimuth_times = state.range(0) != 0;
  size_t i = 0;
  uint64_t points = 0;
  for (auto _ : state) {
    auto scan = ds->read_scan(i, options);
    if (!scan.ok()) {
      state.SkipWithError(scan.error().to_string().c_str());
      return;
    }
    points += scan->cloud.size();
    i = (i + 1) % ds->scan_count();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));  // scans
  state.counters["points/s"] = benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_KittiReadScan)->Arg(1)->Arg(0)->ArgName("azimuth_times")->Unit(benchmark::kMillisecond);

}  // namespace
