// Read throughput of ROS 2 bags: ~200 MB of sensor_msgs/msg/PointCloud2 (100 clouds of 65536 points x 32
// bytes, 2 MiB each) as MCAP with none, lz4 and zstd chunks and as a .db3, made once in setup under the
// temp folder (files stay in the page cache, so this measures parsing and decompression, not the disk).
// MB/s counts message bodies delivered. Run: build/tools/bench/bench_ros2bag
#include <benchmark/benchmark.h>
#include <sqlite3.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include "slict/io/bag_formats.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace {

using slict::Time;
using namespace slict::io;
using slict::msgs::kPointCloud2Ros2;
using slict::msgs::PointCloud2Msg;
using slict::msgs::PointFieldMsg;

constexpr int kClouds = 100;
constexpr uint32_t kPoints = 65536;
constexpr uint32_t kPointStep = 32;  // x y z intensity (float32), t (float32), ring (uint16), padding

/// A spinning-lidar-like cloud: 64 rings, ranges that vary smoothly, coordinates quantised to 1 mm, so the
/// bytes compress about as much as real scans do.
PointCloud2Msg make_cloud(int index) {
  PointCloud2Msg m;
  m.header.stamp = Time::from_ns(1700000000000000000 + int64_t{index} * 100000000);
  m.header.frame_id = "velodyne";
  m.width = kPoints;
  m.fields = {{"x", 0, PointFieldMsg::kFloat32, 1},         {"y", 4, PointFieldMsg::kFloat32, 1},
              {"z", 8, PointFieldMsg::kFloat32, 1},         {"intensity", 12, PointFieldMsg::kFloat32, 1},
              {"t", 16, PointFieldMsg::kFloat32, 1},        {"ring", 20, PointFieldMsg::kUint16, 1}};
  m.point_step = kPointStep;
  m.row_step = kPoints * kPointStep;
  m.is_dense = true;
  m.data.assign(m.row_step, 0);
  uint32_t noise = 12345u + static_cast<uint32_t>(index);
  for (uint32_t k = 0; k < kPoints; ++k) {
    noise = noise * 1664525u + 1013904223u;
    const uint16_t ring = static_cast<uint16_t>(k % 64);
    const double azimuth = 2.0 * M_PI * static_cast<double>(k / 64) / (kPoints / 64);
    const double range = 10.0 + 5.0 * std::sin(3 * azimuth + index * 0.1) + static_cast<double>(noise >> 22) * 1e-3;
    const double elevation = (static_cast<double>(ring) - 32.0) * 0.007;
    const float values[5] = {std::round(static_cast<float>(range * std::cos(azimuth)) * 1000.f) / 1000.f,
                             std::round(static_cast<float>(range * std::sin(azimuth)) * 1000.f) / 1000.f,
                             std::round(static_cast<float>(range * elevation) * 1000.f) / 1000.f,
                             static_cast<float>(noise >> 25), static_cast<float>(k) * 1.5e-6f};
    std::memcpy(m.data.data() + k * kPointStep, values, sizeof(values));
    std::memcpy(m.data.data() + k * kPointStep + 20, &ring, sizeof(ring));
  }
  return m;
}

/// The bag files, written once per process and removed at exit.
class BagFiles {
 public:
  static BagFiles& get() {
    static BagFiles files;
    return files;
  }
  ~BagFiles() { std::filesystem::remove_all(dir_); }
  std::string mcap(Compression c) const {
    return dir_ + (c == Compression::kNone ? "/none.mcap" : c == Compression::kLz4 ? "/lz4.mcap" : "/zstd.mcap");
  }
  std::string db3() const { return dir_ + "/bag.db3"; }
  std::string error;

 private:
  BagFiles() : dir_((std::filesystem::temp_directory_path() / "slict_bench_ros2bag").string()) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    std::vector<std::vector<uint8_t>> bodies;
    for (int i = 0; i < kClouds; ++i) bodies.push_back(encode_pointcloud2(make_cloud(i), Encoding::kCdr));
    for (const Compression c : {Compression::kNone, Compression::kLz4, Compression::kZstd}) write_mcap(c, bodies);
    write_db3(bodies);
  }
  void write_mcap(Compression c, const std::vector<std::vector<uint8_t>>& bodies) {
    auto writer = create_mcap(mcap(c), c);
    if (!writer.ok()) {
      error = writer.error().to_string();
      return;
    }
    const int topic = *(*writer)->add_topic("/points", kPointCloud2Ros2, pointcloud2_definition_ros2());
    for (size_t i = 0; i < bodies.size(); ++i) {
      (void)(*writer)->write(topic, Time::from_ns(1700000000000000000 + int64_t(i) * 100000000), bodies[i]);
    }
    const auto closed = (*writer)->close();
    if (!closed.ok()) error = closed.error().to_string();
  }
  void write_db3(const std::vector<std::vector<uint8_t>>& bodies) {
    sqlite3* db = nullptr;
    sqlite3_open(db3().c_str(), &db);
    sqlite3_exec(db,
                 "BEGIN; CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
                 "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
                 "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT "
                 "NULL, data BLOB NOT NULL); CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
                 "INSERT INTO topics VALUES(1, '/points', 'sensor_msgs/msg/PointCloud2', 'cdr', '');",
                 nullptr, nullptr, nullptr);
    sqlite3_stmt* insert = nullptr;
    sqlite3_prepare_v2(db, "INSERT INTO messages(topic_id, timestamp, data) VALUES(1, ?, ?)", -1, &insert, nullptr);
    for (size_t i = 0; i < bodies.size(); ++i) {
      sqlite3_reset(insert);
      sqlite3_bind_int64(insert, 1, 1700000000000000000 + int64_t(i) * 100000000);
      sqlite3_bind_blob(insert, 2, bodies[i].data(), static_cast<int>(bodies[i].size()), SQLITE_STATIC);
      sqlite3_step(insert);
    }
    sqlite3_finalize(insert);
    if (sqlite3_exec(db, "COMMIT;", nullptr, nullptr, nullptr) != SQLITE_OK) error = sqlite3_errmsg(db);
    sqlite3_close(db);
  }
  std::string dir_;
};

/// Opens `path` with open_bag and reads every message per iteration; `decode` also decodes each cloud.
void read_bag(benchmark::State& state, const std::string& path, bool decode) {
  if (!BagFiles::get().error.empty()) {
    state.SkipWithError(BagFiles::get().error.c_str());
    return;
  }
  state.counters["file_MB"] = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  int64_t bytes = 0;
  for (auto _ : state) {
    auto reader = open_bag(path);
    if (!reader.ok()) {
      state.SkipWithError(reader.error().to_string().c_str());
      return;
    }
    const auto status = (*reader)->read({}, [&](const Message& m) -> slict::Status {
      bytes += static_cast<int64_t>(m.data.size());
      if (decode) {
        auto cloud = decode_pointcloud2(m.data, m.topic->encoding);
        if (!cloud.ok()) return cloud.error();
        benchmark::DoNotOptimize(cloud->data.data());
      } else {
        benchmark::DoNotOptimize(m.data.data());
      }
      return slict::ok_status();
    });
    if (!status.ok()) {
      state.SkipWithError(status.error().to_string().c_str());
      return;
    }
  }
  state.SetBytesProcessed(bytes);
}

void BM_ReadMcapNone(benchmark::State& s) { read_bag(s, BagFiles::get().mcap(Compression::kNone), false); }
void BM_ReadMcapLz4(benchmark::State& s) { read_bag(s, BagFiles::get().mcap(Compression::kLz4), false); }
void BM_ReadMcapZstd(benchmark::State& s) { read_bag(s, BagFiles::get().mcap(Compression::kZstd), false); }
void BM_ReadDb3(benchmark::State& s) { read_bag(s, BagFiles::get().db3(), false); }
void BM_ReadDecodeMcapZstd(benchmark::State& s) { read_bag(s, BagFiles::get().mcap(Compression::kZstd), true); }
void BM_ReadDecodeDb3(benchmark::State& s) { read_bag(s, BagFiles::get().db3(), true); }

BENCHMARK(BM_ReadMcapNone)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_ReadMcapLz4)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_ReadMcapZstd)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_ReadDb3)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_ReadDecodeMcapZstd)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_ReadDecodeDb3)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

}  // namespace
