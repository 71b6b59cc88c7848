// Loop closure timings (BENCHMARK.md "Loop closure"):
// - BM_PoseGraphSolve/N: one loop correction's pose-graph solve, N keyframes 1 m apart on laps of a
//   100 m circle with drifted odometry edges and a loop edge every 10th keyframe after the first lap.
// - BM_MapUpdate/N/B: applying that correction to a surfel map holding N keyframes (2000 points each):
//   every keyframe moved (subtract at the old pose, add at the new one): the worst case; B = 0 one
//   move_keyframe() per keyframe, B = 1 one move_keyframes() for all (as corrections are applied).
// - BM_LoopCorrection/N: one loop correction as slict_offline applies it, N keyframes: the graph already
//   solved with the earlier loops, one new keyframe and its loop edge, the solve from the previous
//   solution, then only the keyframes whose pose changed beyond loop.apply's bounds moved in the map
//   (in one move_keyframes())
//   (counters: solve and map CPU ms, keyframes moved).
// - BM_IcpTargetBuild / BM_IcpRegister: ICP on the real HDL-32E pair of ../shared/data/registration.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "slict/interfaces/lie.hpp"
#include "slict/loop/icp.hpp"
#include "slict/loop/options.hpp"
#include "slict/loop/pose_graph.hpp"
#include "slict/mapping/pcd_ply.hpp"
#ifdef SLICT_BENCH_HAS_MAPPING  // defined by tools/bench/CMakeLists.txt when slict_mapping is built
#include "slict/mapping/surfel_map.hpp"
#endif

namespace {

using slict::Pose;
using slict::loop::Matrix6d;
using slict::loop::PoseGraph;
using slict::loop::PoseGraphOptions;
using slict::loop::Vector6d;

constexpr double kPi = 3.14159265358979323846;
constexpr int kLap = 50;  // keyframes per lap (1 m apart on a circle of radius 50 / 2 pi)

Pose circle_pose(int i) {
  const double a = 2 * kPi * (i % kLap) / kLap;
  const double r = kLap / (2 * kPi);
  return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(a + kPi / 2, Eigen::Vector3d::UnitZ())),
              Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0));
}

/// The graph of one loop correction: odometry edges with a yaw bias and noise, loop edges to the
/// previous lap every 10th keyframe; initial estimates from the odometry chain.
PoseGraph make_graph(int n) {
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 1.0);
  const PoseGraphOptions options;
  PoseGraph graph;
  Pose odom = circle_pose(0);
  (void)graph.add_node(0, odom);
  for (int i = 1; i < n; ++i) {
    Vector6d d;
    d << 1e-4 * noise(rng), 1e-4 * noise(rng), 1.5e-3 + 3e-4 * noise(rng), 5e-3 * noise(rng), 5e-3 * noise(rng),
        5e-3 * noise(rng);
    const Pose edge = slict::loop::oplus(circle_pose(i - 1).inverse() * circle_pose(i), d);
    odom = odom * edge;
    const auto id = static_cast<uint64_t>(i);
    (void)graph.add_node(id, odom);
    (void)graph.add_odometry_edge(id - 1, id, edge, PoseGraph::odometry_information(edge, options));
    if (i >= kLap && i % 10 == 0) {
      Vector6d info_diag;
      info_diag << Eigen::Vector3d::Constant(1e4), Eigen::Vector3d::Constant(2.5e3);
      (void)graph.add_loop_edge(id - kLap, id, circle_pose(i - kLap).inverse() * circle_pose(i),
                                info_diag.asDiagonal());
    }
  }
  return graph;
}

void BM_PoseGraphSolve(benchmark::State& state) {
  const PoseGraph graph = make_graph(static_cast<int>(state.range(0)));
  int iterations = 0;
  for (auto _ : state) {
    auto result = graph.solve(PoseGraphOptions{});
    if (!result.ok()) {
      state.SkipWithError(result.error().message.c_str());
      return;
    }
    iterations = result->summary.iterations;
    benchmark::DoNotOptimize(result->poses.data());
  }
  state.counters["keyframes"] = static_cast<double>(state.range(0));
  state.counters["edges"] = static_cast<double>(graph.edges().size());
  state.counters["lm_iterations"] = iterations;
}
BENCHMARK(BM_PoseGraphSolve)->Arg(100)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

#ifdef SLICT_BENCH_HAS_MAPPING
/// 2000 points of a keyframe in its body frame: ground within 20 m and two walls.
std::shared_ptr<const slict::PointCloud> keyframe_cloud(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-20.0f, 20.0f);
  auto cloud = std::make_shared<slict::PointCloud>();
  for (int k = 0; k < 2000; ++k) {
    slict::Point p;
    const int surface = k % 3;
    p.x = u(rng);
    p.y = surface == 0 ? u(rng) : (surface == 1 ? 8.0f : -8.0f);
    p.z = surface == 0 ? -1.5f : 0.1f * std::abs(u(rng));
    cloud->points.push_back(p);
  }
  return cloud;
}

void BM_MapUpdate(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  auto map = slict::mapping::SurfelMap::create(slict::mapping::SurfelMapOptions{});
  if (!map.ok()) {
    state.SkipWithError(map.error().message.c_str());
    return;
  }
  std::mt19937 rng(2);
  for (int i = 0; i < n; ++i) {
    slict::Keyframe kf;
    kf.id = static_cast<uint64_t>(i);
    kf.T_world_body = circle_pose(i);
    kf.cloud_body = keyframe_cloud(rng);
    if (!map->insert_keyframe(kf).ok()) {
      state.SkipWithError("insert_keyframe failed");
      return;
    }
  }
  // The correction: every keyframe moves by a few centimetres (alternating, so each round is a move).
  // Second argument 0: one move_keyframe() per keyframe; 1: all of them in one move_keyframes().
  const bool batched = state.range(1) != 0;
  int round = 0;
  std::vector<std::pair<uint64_t, Pose>> moves(static_cast<size_t>(n));
  for (auto _ : state) {
    const double shift = (round++ % 2 == 0) ? 0.05 : 0.0;
    for (int i = 0; i < n; ++i) {
      Pose moved = circle_pose(i);
      moved.p.x() += shift;
      moves[static_cast<size_t>(i)] = {static_cast<uint64_t>(i), moved};
      if (!batched && !map->move_keyframe(static_cast<uint64_t>(i), moved).ok()) {
        state.SkipWithError("move_keyframe failed");
        return;
      }
    }
    if (batched && !map->move_keyframes(moves).ok()) {
      state.SkipWithError("move_keyframes failed");
      return;
    }
  }
  state.counters["keyframes"] = n;
  state.counters["points_moved"] = 2000.0 * n;
}
BENCHMARK(BM_MapUpdate)->ArgsProduct({{100, 1000, 5000}, {0, 1}})->ArgNames({"keyframes", "batched"})->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(2);

bool changed_beyond(const Pose& a, const Pose& b, const slict::loop::ApplyOptions& apply) {
  const double deg = slict::lie::log_quat(a.q.conjugate() * b.q).norm() * 180.0 / kPi;
  return (a.p - b.p).norm() > apply.min_translation || deg > apply.min_rotation_deg;
}

void BM_LoopCorrection(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  // The graph as the loop closer holds it: every earlier loop already solved.
  PoseGraph graph = make_graph(n);
  auto first = graph.solve(PoseGraphOptions{});
  if (!first.ok()) {
    state.SkipWithError(first.error().message.c_str());
    return;
  }
  for (const auto& [id, pose] : first->poses) (void)graph.set_estimate(id, pose);
  auto map = slict::mapping::SurfelMap::create(slict::mapping::SurfelMapOptions{});
  std::mt19937 rng(2);
  for (const auto& [id, pose] : graph.estimates()) {
    slict::Keyframe kf{id, slict::Time::from_ns(static_cast<int64_t>(id)), pose, keyframe_cloud(rng)};
    if (!map.ok() || !map->insert_keyframe(kf).ok()) {
      state.SkipWithError("map insertion failed");
      return;
    }
  }
  // The new keyframe: one drifted odometry step past the last, and its loop edge to the previous lap.
  const auto id = static_cast<uint64_t>(n);
  Vector6d drift;
  drift << 0.0, 0.0, 2e-3, 0.01, -0.01, 0.0;
  const Pose step = slict::loop::oplus(circle_pose(n - 1).inverse() * circle_pose(n), drift);
  const Pose last = graph.estimates().back().second;
  (void)graph.add_node(id, last * step);
  (void)graph.add_odometry_edge(id - 1, id, step, PoseGraph::odometry_information(step, PoseGraphOptions{}));
  Vector6d info_diag;
  info_diag << Eigen::Vector3d::Constant(1e4), Eigen::Vector3d::Constant(2.5e3);
  (void)graph.add_loop_edge(id - kLap, id, circle_pose(n - kLap).inverse() * circle_pose(n), info_diag.asDiagonal());
  const slict::loop::ApplyOptions apply;
  double solve_cpu = 0, map_cpu = 0;
  size_t moved = 0;
  int iterations = 0;
  for (auto _ : state) {
    double t0 = slict::process_cpu_seconds();
    auto solved = graph.solve(PoseGraphOptions{});
    solve_cpu += slict::process_cpu_seconds() - t0;
    if (!solved.ok()) {
      state.SkipWithError(solved.error().message.c_str());
      return;
    }
    iterations = solved->summary.iterations;
    std::vector<std::pair<uint64_t, Pose>> changes;
    for (size_t i = 0; i + 1 < solved->poses.size(); ++i) {  // the new keyframe is not in the map yet
      if (changed_beyond(graph.estimates()[i].second, solved->poses[i].second, apply)) changes.push_back(solved->poses[i]);
    }
    t0 = slict::process_cpu_seconds();
    (void)map->move_keyframes(changes);
    map_cpu += slict::process_cpu_seconds() - t0;
    moved = changes.size();
    state.PauseTiming();
    for (auto& [kf, pose] : changes) pose = graph.estimates()[kf].second;
    (void)map->move_keyframes(changes);
    state.ResumeTiming();
  }
  const double iters = static_cast<double>(state.iterations());
  state.counters["keyframes"] = n;
  state.counters["lm_iterations"] = iterations;
  state.counters["moved"] = static_cast<double>(moved);
  state.counters["solve_cpu_ms"] = 1e3 * solve_cpu / iters;
  state.counters["map_cpu_ms"] = 1e3 * map_cpu / iters;
}
BENCHMARK(BM_LoopCorrection)->Arg(100)->Arg(400)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(3);
#endif

/// A cloud of the real pair (empty when the data is absent).
slict::loop::Points read_ply(const std::string& path) {
  auto cloud = slict::mapping::read_point_cloud(path);
  return cloud.ok() ? slict::loop::to_points(*cloud) : slict::loop::Points{};
}

const std::string kPairDir = std::string(SLICT_DATA_DIR) + "/registration/small_gicp/";

void BM_IcpTargetBuild(benchmark::State& state) {
  const auto target = slict::loop::voxel_downsample(read_ply(kPairDir + "target.ply"), 0.1);
  if (target.empty()) {
    state.SkipWithError("no registration data (SLICT_DATA_DIR)");
    return;
  }
  for (auto _ : state) {
    auto built = slict::loop::IcpTarget::build(target, slict::loop::IcpOptions{});
    benchmark::DoNotOptimize(built.ok());
  }
  state.counters["target_points"] = static_cast<double>(target.size());
}
BENCHMARK(BM_IcpTargetBuild)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

void BM_IcpRegister(benchmark::State& state) {
  const auto source = read_ply(kPairDir + "source.ply");
  const auto target = slict::loop::voxel_downsample(read_ply(kPairDir + "target.ply"), 0.1);
  if (source.empty() || target.empty()) {
    state.SkipWithError("no registration data (SLICT_DATA_DIR)");
    return;
  }
  int iterations = 0;
  for (auto _ : state) {
    // A fresh target each time, as the loop closer builds one per candidate: its normals are computed
    // on demand by this registration (icp.hpp), so they are part of what is timed.
    auto built = slict::loop::IcpTarget::build(target, slict::loop::IcpOptions{});
    if (!built.ok()) {
      state.SkipWithError(built.error().message.c_str());
      return;
    }
    auto result = slict::loop::register_point_to_plane(source, *built, Pose(), slict::loop::IcpOptions{});
    iterations = result.ok() ? result->iterations : -1;
    benchmark::DoNotOptimize(iterations);
  }
  state.counters["icp_iterations"] = iterations;
  state.counters["source_points"] = static_cast<double>(source.size());
}
BENCHMARK(BM_IcpRegister)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

}  // namespace
