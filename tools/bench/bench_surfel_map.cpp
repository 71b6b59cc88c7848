// Surfel map timings (BENCHMARK.md "Surfel map"). Data: the 77 KITTI frames of drive 0005 with their
// ground-truth poses (SLICT_UNPACKED_DATA_DIR/kitti_0005_head + SLICT_DATA_DIR/kitti_0005_head.gt_velo.kitti),
// the 16 BALM keyframes (SLICT_UNPACKED_DATA_DIR/balm_head), and synthetic 16,384-point scans of a room.
// The folders come from the environment variables of those names, else from the build folder's
// CMakeCache.txt (this executable lives in <build>/tools/bench). Benchmarks whose data is missing skip.
// Times: wall (real) time and process CPU time of all threads; threads = TBB's allowed parallelism.
//
// - BM_Insert/<set>/<leaf mm>/<threads>: builds the whole map (every scan a keyframe); items = points.
//   Counters: nodes, node memory (MB, and B per point), process RSS growth (MB).
// - BM_Query/<set>/<leaf mm>/<threads>: the association (METHOD.md step 4, reference defaults, finest
//   depth kept) of one full scan against that map; items = points; counter: associated (%).
// - BM_QueryAll/...: the same keeping every passing surfel (all scales).
// - BM_GrowthInsert/<M points>, BM_GrowthQuery/<M points>: one map grown from 1 to 20 million points
//   (see Growth below); insertion of the same ~1 M points into fresh space at that size, and the
//   association of KITTI frame 38, whose neighbourhood never changes, at that size (0.05 m leaf, 1 thread).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "slict/interfaces/trajectory_io.hpp"
#include "slict/io/balm_poses.hpp"
#include "slict/io/kitti_raw.hpp"
#include "slict/mapping/pcd_ply.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace {

using slict::Keyframe;
using slict::PointCloud;
using slict::Pose;
using slict::mapping::AssociationBatch;
using slict::mapping::AssociationKeep;
using slict::mapping::SurfelMap;
using slict::mapping::SurfelMapOptions;

struct Scan {
  Pose T_world_scan;
  std::shared_ptr<PointCloud> cloud;
};

struct DataSet {
  std::string name;
  std::vector<Scan> scans;
  size_t query_scan = 0;
  size_t points = 0;
};

// ---- data location ----

std::string cache_value(const std::string& key) {
  char exe[4096] = {};
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  if (n <= 0) return "";
  std::string dir(exe, static_cast<size_t>(n));
  for (int up = 0; up < 3; ++up) dir = dir.substr(0, dir.find_last_of('/'));  // <build>/tools/bench/bench_x
  std::ifstream cache(dir + "/CMakeCache.txt");
  std::string line;
  const std::string prefix = key + ":";
  while (std::getline(cache, line)) {
    if (line.rfind(prefix, 0) == 0) return line.substr(line.find('=') + 1);
  }
  return key == "SLICT_UNPACKED_DATA_DIR" ? dir + "/data" : "";
}

std::string data_dir(const char* key) {
  if (const char* v = std::getenv(key); v && *v) return v;
  return cache_value(key);
}

// ---- data sets ----

std::optional<DataSet> load_kitti() {
  const std::string root = data_dir("SLICT_UNPACKED_DATA_DIR") + "/kitti_0005_head";
  const std::string gt = data_dir("SLICT_DATA_DIR") + "/kitti_0005_head.gt_velo.kitti";
  auto ds = slict::io::KittiRawDataset::open(root);
  auto poses = slict::read_trajectory(gt, slict::TrajectoryFormat::kKitti);
  if (!ds || !poses || poses->size() < ds->scan_count()) return std::nullopt;
  DataSet d{"kitti", {}, 38, 0};
  slict::io::KittiScanOptions so;
  so.azimuth_times = false;
  for (size_t i = 0; i < ds->scan_count(); ++i) {
    auto s = ds->read_scan(i, so);
    if (!s) return std::nullopt;
    d.points += s->cloud.size();
    d.scans.push_back({(*poses)[i].pose, std::make_shared<PointCloud>(std::move(s->cloud))});
  }
  return d;
}

std::optional<DataSet> load_balm() {
  const std::string root = data_dir("SLICT_UNPACKED_DATA_DIR") + "/balm_head";
  auto poses = slict::io::read_balm_poses(root + "/alidarPose.csv");
  if (!poses) return std::nullopt;
  DataSet d{"balm", {}, 8, 0};
  for (size_t k = 0; k < poses->size(); ++k) {
    auto c = slict::mapping::read_point_cloud(root + "/full" + std::to_string(k) + ".pcd");
    if (!c) return std::nullopt;
    d.points += c->size();
    d.scans.push_back({(*poses)[k].pose, std::make_shared<PointCloud>(std::move(*c))});
  }
  return d;
}

/// A 16-ring x 1024-column spinning lidar (+-15 deg) driven through a 30 x 16 x 5 m hall with four
/// 1 m pillars; ranges with 1 cm Gaussian noise. 100 scans 0.15 m apart.
std::optional<DataSet> make_synthetic() {
  struct Box {
    Eigen::Vector3d lo, hi;
  };
  const Box hall{{-15, -8, -1.5}, {15, 8, 3.5}};
  const std::vector<Box> pillars = {{{-6, -4, -1.5}, {-5, -3, 3.5}}, {{4, 3, -1.5}, {5, 4, 3.5}},
                                    {{-2, 4, -1.5}, {-1, 5, 3.5}},   {{8, -5, -1.5}, {9, -4, 3.5}}};
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  DataSet d{"synthetic", {}, 50, 0};
  for (int s = 0; s < 100; ++s) {
    const Eigen::Vector3d origin(-10 + 0.15 * s, -1.0 + 0.5 * std::sin(0.05 * s), 0.0);
    const Pose T(Eigen::Quaterniond(Eigen::AngleAxisd(0.02 * s, Eigen::Vector3d::UnitZ())), origin);
    auto cloud = std::make_shared<PointCloud>();
    for (int ring = 0; ring < 16; ++ring) {
      const double el = (-15.0 + 2.0 * ring) * M_PI / 180;
      for (int col = 0; col < 1024; ++col) {
        const double az = 2 * M_PI * col / 1024;
        const Eigen::Vector3d dir_body(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        const Eigen::Vector3d dir = T.q * dir_body;
        double t_hit = 1e9;
        for (int a = 0; a < 3; ++a) {  // inside the hall: exit through its walls
          if (dir[a] != 0) t_hit = std::min(t_hit, ((dir[a] > 0 ? hall.hi[a] : hall.lo[a]) - origin[a]) / dir[a]);
        }
        for (const Box& b : pillars) {  // slab test
          double t0 = 0, t1 = 1e9;
          for (int a = 0; a < 3; ++a) {
            const double ta = (b.lo[a] - origin[a]) / dir[a], tb = (b.hi[a] - origin[a]) / dir[a];
            t0 = std::max(t0, std::min(ta, tb));
            t1 = std::min(t1, std::max(ta, tb));
          }
          if (t0 <= t1 && t0 > 0) t_hit = std::min(t_hit, t0);
        }
        const Eigen::Vector3d p = dir_body * (t_hit + noise(rng));
        slict::Point q;
        q.x = static_cast<float>(p.x());
        q.y = static_cast<float>(p.y());
        q.z = static_cast<float>(p.z());
        cloud->points.push_back(q);
      }
    }
    d.points += cloud->size();
    d.scans.push_back({T, cloud});
  }
  return d;
}

const DataSet* data_set(const std::string& name) {
  static std::map<std::string, std::optional<DataSet>> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    std::optional<DataSet> d = name == "kitti" ? load_kitti() : name == "balm" ? load_balm() : make_synthetic();
    it = cache.emplace(name, std::move(d)).first;
  }
  return it->second ? &*it->second : nullptr;
}

// ---- helpers ----

double rss_mb() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * 4096.0 * 1e-6;
}

SurfelMap build(const DataSet& d, double leaf, size_t first = 0, size_t count = ~size_t{0}) {
  SurfelMapOptions o;
  o.leaf_size = leaf;
  SurfelMap map = std::move(SurfelMap::create(o)).value();
  for (size_t i = first; i < std::min(d.scans.size(), first + count); ++i) {
    Keyframe kf;
    kf.id = i;
    kf.T_world_body = d.scans[i].T_world_scan;
    kf.cloud_body = d.scans[i].cloud;
    if (!map.insert_keyframe(kf).ok()) std::abort();
  }
  return map;
}

/// Maps built once per (set, leaf) for the query benchmarks.
const SurfelMap& cached_map(const DataSet& d, double leaf) {
  static std::map<std::pair<std::string, double>, std::unique_ptr<SurfelMap>> cache;
  auto& slot = cache[{d.name, leaf}];
  if (!slot) {
    slot = std::make_unique<SurfelMap>(build(d, leaf));
    slot->refresh_surfels();
  }
  return *slot;
}

struct QueryScan {
  std::vector<Eigen::Vector3d> f_world;
  std::vector<double> range;
};

QueryScan query_scan(const DataSet& d, const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  QueryScan q;
  const Scan& s = d.scans[d.query_scan];
  for (const slict::Point& p : s.cloud->points) {
    if (!p.xyz().allFinite()) continue;
    q.f_world.push_back(s.T_world_scan * p.xyz_d() + offset);
    q.range.push_back(p.xyz_d().norm());
  }
  return q;
}

// ---- benchmarks ----

void BM_Insert(benchmark::State& state, const std::string& set) {
  const DataSet* d = data_set(set);
  if (!d) {
    state.SkipWithError("data set not found");
    return;
  }
  const double leaf = static_cast<double>(state.range(0)) * 1e-3;
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(1)));
  slict::mapping::MapStats stats;
  double rss = 0;
  for (auto _ : state) {
    const double rss0 = rss_mb();
    SurfelMap map = build(*d, leaf);
    state.PauseTiming();
    rss = rss_mb() - rss0;
    stats = map.stats();
    state.ResumeTiming();
  }
  size_t nodes = 0;
  for (const auto& l : stats.levels) nodes += l.nodes;
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(d->points));
  state.counters["scans"] = static_cast<double>(d->scans.size());
  state.counters["nodes"] = static_cast<double>(nodes);
  state.counters["node_MB"] = static_cast<double>(stats.node_bytes) * 1e-6;
  state.counters["B_per_point"] = static_cast<double>(stats.node_bytes) / static_cast<double>(d->points);
  state.counters["rss_MB"] = rss;
}

void run_query(benchmark::State& state, const std::string& set, AssociationKeep keep) {
  const DataSet* d = data_set(set);
  if (!d) {
    state.SkipWithError("data set not found");
    return;
  }
  const double leaf = static_cast<double>(state.range(0)) * 1e-3;
  const SurfelMap& map = cached_map(*d, leaf);
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(1)));
  const QueryScan q = query_scan(*d);
  slict::mapping::AssociationOptions o = map.options().association;
  o.keep = keep;
  AssociationBatch batch;
  map.associate_batch(q.f_world, q.range, o, batch);  // warm the output buffers
  for (auto _ : state) {
    map.associate_batch(q.f_world, q.range, o, batch);
    benchmark::DoNotOptimize(batch.matches.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(q.f_world.size()));
  state.counters["query_points"] = static_cast<double>(q.f_world.size());
  state.counters["associated_pct"] = 100.0 * static_cast<double>(batch.associated_points()) / static_cast<double>(q.f_world.size());
  state.counters["matches_per_point"] = static_cast<double>(batch.matches.size()) / static_cast<double>(q.f_world.size());
  state.counters["us_per_point"] = benchmark::Counter(static_cast<double>(q.f_world.size()) * 1e-6,
                                                      benchmark::Counter::kIsIterationInvariantRate |
                                                          benchmark::Counter::kInvert);
}

void BM_Query(benchmark::State& state, const std::string& set) { run_query(state, set, AssociationKeep::kFinest); }
void BM_QueryAll(benchmark::State& state, const std::string& set) { run_query(state, set, AssociationKeep::kAll); }

/// The growing map. It starts with KITTI frames 34..41 around the query frame 38 (~1 M points); every
/// later million is the same 8 frames placed 1 km further along y (the "probe", timed), and the fill
/// in between is copies of the whole drive placed 1 km further along x each. So frame 38's
/// neighbourhood never changes, and every timed insertion has the same content into fresh space.
struct Growth {
  std::unique_ptr<SurfelMap> map;
  uint64_t next_id = 0;
  size_t points = 0;
  size_t fill_scans = 0;
  int probes = 0;
};

Growth& growth() {
  static Growth g;
  return g;
}

constexpr size_t kProbeFirst = 34, kProbeCount = 8;

bool insert_scan(const DataSet& d, size_t i, const Eigen::Vector3d& offset) {
  Growth& g = growth();
  Keyframe kf;
  kf.id = g.next_id++;
  kf.T_world_body = Pose(Eigen::Quaterniond::Identity(), offset) * d.scans[i].T_world_scan;
  kf.cloud_body = d.scans[i].cloud;
  if (!g.map->insert_keyframe(kf).ok()) return false;
  g.points += kf.cloud_body->size();
  return true;
}

bool insert_probe(const DataSet& d) {
  Growth& g = growth();
  const Eigen::Vector3d offset(0, 1000.0 * g.probes++, 0);
  for (size_t i = kProbeFirst; i < kProbeFirst + kProbeCount; ++i) {
    if (!insert_scan(d, i, offset)) return false;
  }
  return true;
}

bool fill_to(const DataSet& d, size_t target_points) {
  Growth& g = growth();
  while (g.points < target_points) {
    const size_t copy = 1 + g.fill_scans / d.scans.size(), i = g.fill_scans % d.scans.size();
    ++g.fill_scans;
    if (!insert_scan(d, i, Eigen::Vector3d(1000.0 * static_cast<double>(copy), 0, 0))) return false;
  }
  return true;
}

void BM_GrowthInsert(benchmark::State& state) {
  const DataSet* d = data_set("kitti");
  if (!d) {
    state.SkipWithError("data set not found");
    return;
  }
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
  Growth& g = growth();
  if (!g.map) {
    SurfelMapOptions o;
    o.leaf_size = 0.05;
    g.map = std::make_unique<SurfelMap>(std::move(SurfelMap::create(o)).value());
  }
  const size_t target = static_cast<size_t>(state.range(0)) * 1000000;
  size_t inserted = 0;
  for (auto _ : state) {
    state.PauseTiming();
    if (g.points > 0 && !fill_to(*d, target - std::min(target, size_t{1000000}))) state.SkipWithError("insert failed");
    const size_t before = g.points;
    state.ResumeTiming();
    if (!insert_probe(*d)) state.SkipWithError("insert failed");
    inserted += g.points - before;
  }
  const auto stats = g.map->stats();
  state.SetItemsProcessed(static_cast<int64_t>(inserted));
  state.counters["map_points"] = static_cast<double>(g.points);
  state.counters["node_MB"] = static_cast<double>(stats.node_bytes) * 1e-6;
  state.counters["B_per_point"] = static_cast<double>(stats.node_bytes) / static_cast<double>(g.points);
}

void BM_GrowthQuery(benchmark::State& state) {
  const DataSet* d = data_set("kitti");
  if (!d || !growth().map) {
    state.SkipWithError("no growth map");
    return;
  }
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
  const SurfelMap& map = *growth().map;
  const QueryScan q = query_scan(*d);
  slict::mapping::AssociationOptions o = map.options().association;
  o.keep = AssociationKeep::kFinest;
  AssociationBatch batch;
  map.associate_batch(q.f_world, q.range, o, batch);  // computes the surfels it needs, warms buffers
  for (auto _ : state) {
    map.associate_batch(q.f_world, q.range, o, batch);
    benchmark::DoNotOptimize(batch.matches.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(q.f_world.size()));
  state.counters["map_points"] = static_cast<double>(growth().points);
  state.counters["associated_pct"] = 100.0 * static_cast<double>(batch.associated_points()) / static_cast<double>(q.f_world.size());
  state.counters["us_per_point"] = benchmark::Counter(static_cast<double>(q.f_world.size()) * 1e-6,
                                                      benchmark::Counter::kIsIterationInvariantRate |
                                                          benchmark::Counter::kInvert);
}

int register_all() {
  for (const char* set : {"kitti", "balm", "synthetic"}) {
    const std::string s = set;
    for (const int leaf : {50, 100}) {
      if (s != "kitti" && leaf == 100) continue;  // the reference table has 0.1 m for KITTI only
      for (const int threads : {1, 2}) {
        benchmark::RegisterBenchmark(("BM_Insert/" + s).c_str(), BM_Insert, s)
            ->Args({leaf, threads})->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
        benchmark::RegisterBenchmark(("BM_Query/" + s).c_str(), BM_Query, s)
            ->Args({leaf, threads})->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
        benchmark::RegisterBenchmark(("BM_QueryAll/" + s).c_str(), BM_QueryAll, s)
            ->Args({leaf, threads})->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
      }
    }
  }
  for (const int millions : {1, 2, 5, 10, 20}) {
    benchmark::RegisterBenchmark("BM_GrowthInsert", BM_GrowthInsert)->Arg(millions)->Iterations(1)
        ->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
    benchmark::RegisterBenchmark("BM_GrowthQuery", BM_GrowthQuery)->Arg(millions)
        ->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
  }
  return 0;
}

const int registered = register_all();

}  // namespace
