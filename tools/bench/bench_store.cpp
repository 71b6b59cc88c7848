// The keyframe store (slict/mapping/keyframe_store.hpp): the cost of committing one keyframe with each
// synchronous policy (what the map server pays before it acknowledges a keyframe), and of reading a store
// back (what a restarted map server reads before it rebuilds its map). Keyframes of 15 000 points (360 kB of
// cloud), the size of the simulated sequences' keyframes. Results: BENCHMARK.md "Keyframe store".
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "slict/mapping/keyframe_store.hpp"

namespace {

namespace fs = std::filesystem;
using slict::mapping::KeyframeStore;

constexpr size_t kPoints = 15000;

slict::Keyframe keyframe(uint64_t id) {
  static const auto cloud = [] {
    auto c = std::make_shared<slict::PointCloud>();
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-30.f, 30.f);
    for (size_t i = 0; i < kPoints; ++i) {
      slict::Point p;
      p.x = u(rng);
      p.y = u(rng);
      p.z = u(rng) * 0.1f;
      p.dt_ns = static_cast<int32_t>(i * 6000);
      c->points.push_back(p);
    }
    return c;
  }();
  slict::Keyframe kf;
  kf.id = id;
  kf.stamp = slict::Time::from_ns(static_cast<int64_t>(id) * 100000000);
  kf.cloud_body = cloud;
  return kf;
}

std::string fresh(const std::string& name) {
  // In the working directory: fsync costs what the disk under it costs (a tmpfs would make it free).
  const std::string path = (fs::current_path() / ("slict_bench_store_" + name + ".db")).string();
  for (const std::string& f : {path, path + "-wal", path + "-shm", path + ".lock"}) fs::remove(f);
  return path;
}

void BM_StorePut(benchmark::State& state) {
  const auto sync = static_cast<slict::StoreSyncPolicy>(state.range(0));
  const std::string path = fresh(sync == slict::StoreSyncPolicy::kFull ? "full" : "normal");
  auto store = KeyframeStore::open(path, sync);
  if (!store.ok()) {
    state.SkipWithError(store.error().message.c_str());
    return;
  }
  uint64_t id = 0;
  for (auto _ : state) {
    const slict::Keyframe kf = keyframe(id++);
    if (!store->put(kf, kf.T_world_body).ok()) state.SkipWithError("put failed");
  }
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(kPoints * 24));
  state.SetLabel(sync == slict::StoreSyncPolicy::kFull ? "synchronous full" : "synchronous normal");
}
BENCHMARK(BM_StorePut)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(3.0);

void BM_StoreRead(benchmark::State& state) {
  const std::string path = fresh("read");
  {
    auto store = KeyframeStore::open(path, slict::StoreSyncPolicy::kNormal);
    for (int64_t i = 0; i < state.range(0); ++i) {
      const slict::Keyframe kf = keyframe(static_cast<uint64_t>(i));
      (void)store->put(kf, kf.T_world_body);
    }
  }
  for (auto _ : state) {
    auto contents = slict::mapping::read_keyframe_store(path);
    if (!contents.ok() || contents->keyframes.size() != static_cast<size_t>(state.range(0))) state.SkipWithError("read failed");
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_StoreRead)->Arg(200)->Unit(benchmark::kMillisecond);

}  // namespace
