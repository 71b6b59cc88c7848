// Read throughput of the ROS 1 bag reader: a ~200 MB bag of PointCloud2 messages (written once per
// compression into /tmp by the setup), opened and read whole, every message body touched.
// Reports bytes of message bodies delivered per second (MB/s), for none, bz2 and lz4 chunks.
//   bench_rosbag1 --benchmark_filter=Read
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>

#include "slict/io/bag_formats.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace {

using slict::io::Compression;

constexpr uint32_t kPointsPerCloud = 131072 / 2;  // a 64-beam lidar's ~65k points
constexpr uint32_t kPointStep = 32;               // x y z intensity t ring + padding
constexpr int kClouds = 96;                       // 96 x 2 MiB = ~200 MB

/// A cloud with plausible, partly compressible content: float coordinates on rings, small ints.
slict::msgs::PointCloud2Msg make_cloud(int index, std::mt19937& rng) {
  slict::msgs::PointCloud2Msg m;
  m.header.seq = static_cast<uint32_t>(index);
  m.header.stamp = slict::Time::from_sec_nsec(1700000000 + index / 10, (index % 10) * 100000000);
  m.header.frame_id = "velodyne";
  m.width = kPointsPerCloud;
  m.fields = {{"x", 0, slict::msgs::PointFieldMsg::kFloat32, 1},  {"y", 4, slict::msgs::PointFieldMsg::kFloat32, 1},
              {"z", 8, slict::msgs::PointFieldMsg::kFloat32, 1},  {"intensity", 16, slict::msgs::PointFieldMsg::kFloat32, 1},
              {"t", 20, slict::msgs::PointFieldMsg::kFloat32, 1}, {"ring", 24, slict::msgs::PointFieldMsg::kUint16, 1}};
  m.point_step = kPointStep;
  m.row_step = kPointStep * m.width;
  m.data.assign(static_cast<size_t>(m.row_step), 0);
  std::uniform_real_distribution<float> range(1.0f, 80.0f);
  for (uint32_t p = 0; p < kPointsPerCloud; ++p) {
    const float r = range(rng);
    const float values[6] = {r * 0.7f, r * 0.7f, static_cast<float>(p % 64) * 0.05f - 1.6f, static_cast<float>(p % 100),
                             static_cast<float>(p) * 1.5e-6f, 0.0f};
    const auto ring = static_cast<uint16_t>(p % 64);
    uint8_t* at = m.data.data() + static_cast<size_t>(p) * kPointStep;
    std::memcpy(at, values, 12);
    std::memcpy(at + 16, values + 3, 8);
    std::memcpy(at + 24, &ring, 2);
  }
  m.is_dense = true;
  return m;
}

/// Writes the benchmark bag for `compression`; returns its path, or "" when writing failed.
std::string write_bench_bag(Compression compression) {
  const char* name = compression == Compression::kBz2 ? "bz2" : compression == Compression::kLz4 ? "lz4" : "none";
  const std::string path = std::string("/tmp/slict_bench_rosbag1_") + name + ".bag";
  auto writer = slict::io::create_rosbag1(path, compression);
  if (!writer.ok()) return "";
  const int topic = *(*writer)->add_topic("/points", slict::msgs::kPointCloud2Ros1, "");
  std::mt19937 rng(7);
  for (int k = 0; k < kClouds; ++k) {
    const auto body = slict::io::encode_pointcloud2(make_cloud(k, rng), slict::io::Encoding::kRos1);
    if (!(*writer)->write(topic, slict::Time::from_sec_nsec(1700000000 + k / 10, (k % 10) * 100000000), body).ok()) {
      return "";
    }
  }
  return (*writer)->close().ok() ? path : "";
}

/// The benchmark bag for `compression`, written once per process.
std::string bench_bag(Compression compression) {
  static std::map<Compression, std::string> paths;
  if (paths.count(compression) == 0) paths[compression] = write_bench_bag(compression);
  return paths[compression];
}

void BM_ReadRosbag1(benchmark::State& state, Compression compression) {
  const std::string path = bench_bag(compression);
  if (path.empty()) {
    state.SkipWithError("could not write the benchmark bag");
    return;
  }
  int64_t bytes = 0;
  for (auto _ : state) {
    auto reader = slict::io::open_rosbag1(path);
    if (!reader.ok()) {
      state.SkipWithError(reader.error().to_string().c_str());
      return;
    }
    uint64_t checksum = 0;
    const slict::Status status = (*reader)->read({}, [&](const slict::io::Message& m) {
      bytes += static_cast<int64_t>(m.data.size());
      checksum += m.data[m.data.size() / 2];
      return slict::ok_status();
    });
    if (!status.ok()) {
      state.SkipWithError(status.error().to_string().c_str());
      return;
    }
    benchmark::DoNotOptimize(checksum);
  }
  state.SetBytesProcessed(bytes);
}

BENCHMARK_CAPTURE(BM_ReadRosbag1, none, Compression::kNone)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_ReadRosbag1, lz4, Compression::kLz4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_ReadRosbag1, bz2, Compression::kBz2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
