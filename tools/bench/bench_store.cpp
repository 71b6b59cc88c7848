// The keyframe store (slict/mapping/keyframe_store.hpp): the cost of committing one keyframe with each
// synchronous policy (what the map server pays before it acknowledges a keyframe), and of reading a store
// back (what a restarted map server reads before it rebuilds its map), and of a correction's new world poses
// (KeyframeStore::update: rows of the worlds table), against what schema version 1 did (an UPDATE of each moved
// keyframe's row, which made SQLite read the row's cloud). Keyframes of 15 000 points (360 kB of cloud), the
// size of the simulated sequences' keyframes. Results: BENCHMARK.md "Keyframe store".
#include <benchmark/benchmark.h>

#include <sqlite3.h>

#include <filesystem>
#include <random>
#include <vector>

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

/// Rewrites the closed store `path` with pages of `page` bytes (a VACUUM: the same rows), as stores were made
/// before version 2 (4096); empty when done, else SQLite's message.
std::string repage(const std::string& path, int64_t page) {
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  const std::string sql = "PRAGMA journal_mode = DELETE; PRAGMA page_size = " + std::to_string(page) +
                          "; VACUUM; PRAGMA journal_mode = WAL";
  std::string error;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK) error = sqlite3_errmsg(db);
  sqlite3_close(db);
  return error;
}

/// What a map server reads back for a correction: the clouds of 100 of 300 stored keyframes, by id, in one
/// KeyframeStore::clouds() call, from a store with pages of Arg bytes (65536 as open() makes them; 4096, the
/// page size before, by a VACUUM of the same store).
void BM_StoreClouds(benchmark::State& state) {
  const auto page = state.range(0);
  const std::string path = fresh("clouds_" + std::to_string(page));
  {
    auto store = KeyframeStore::open(path, slict::StoreSyncPolicy::kNormal);
    for (uint64_t i = 0; i < 300; ++i) {
      const slict::Keyframe kf = keyframe(i);
      (void)store->put(kf, kf.T_world_body);
    }
  }
  if (page != 65536) {
    if (const std::string e = repage(path, page); !e.empty()) state.SkipWithError(e.c_str());
  }
  auto store = KeyframeStore::open(path, slict::StoreSyncPolicy::kNormal);
  if (!store.ok()) {
    state.SkipWithError(store.error().message.c_str());
    return;
  }
  std::vector<uint64_t> ids;
  for (uint64_t i = 0; i < 300; i += 3) ids.push_back(i);
  for (auto _ : state) {
    auto clouds = store->clouds(0, ids);
    if (!clouds.ok() || clouds->size() != ids.size()) state.SkipWithError("read failed");
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(ids.size()));
  state.SetLabel("pages of " + std::to_string(page) + " bytes");
}
BENCHMARK(BM_StoreClouds)->Arg(4096)->Arg(65536)->Unit(benchmark::kMillisecond)->MinTime(2.0);

/// One correction that moves every one of 300 stored keyframes: KeyframeStore::update (Arg 2, schema version 2),
/// or the statement version 1 ran for each (Arg 1: the keyframes row's world and world_crc rewritten), through a
/// second connection to the same file, each in one transaction (synchronous normal); version 1 on the 4 kB
/// pages its stores had.
void BM_StoreCorrection(benchmark::State& state) {
  constexpr uint64_t kKeyframes = 300;
  const bool v1 = state.range(0) == 1;
  const std::string path = fresh(v1 ? "update_v1" : "update_v2");
  {
    auto made = KeyframeStore::open(path, slict::StoreSyncPolicy::kNormal);
    for (uint64_t i = 0; i < kKeyframes; ++i) {
      const slict::Keyframe kf = keyframe(i);
      (void)made->put(kf, kf.T_world_body);
    }
  }
  if (v1) {
    if (const std::string e = repage(path, 4096); !e.empty()) state.SkipWithError(e.c_str());
  }
  auto store = KeyframeStore::open(path, slict::StoreSyncPolicy::kNormal);
  if (!store.ok()) {
    state.SkipWithError(store.error().message.c_str());
    return;
  }
  sqlite3* db = nullptr;
  sqlite3_stmt* st = nullptr;
  if (v1) {
    sqlite3_open(path.c_str(), &db);
    sqlite3_exec(db, "PRAGMA synchronous = NORMAL", nullptr, nullptr, nullptr);
    sqlite3_prepare_v2(db, "UPDATE keyframes SET world = ?, world_crc = ? WHERE robot = 0 AND id = ?", -1, &st, nullptr);
  }
  double dx = 0;
  for (auto _ : state) {
    dx += 0.01;
    std::vector<slict::KeyframePose> moved;
    for (uint64_t i = 0; i < kKeyframes; ++i) moved.push_back({i, slict::Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(dx, 0, 0))});
    if (!v1) {
      if (!store->update(0, moved, nullptr).ok()) state.SkipWithError("update failed");
      continue;
    }
    sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
    for (const slict::KeyframePose& k : moved) {
      const double v[7] = {k.T_world_body.p.x(), 0, 0, 0, 0, 0, 1};
      sqlite3_bind_blob(st, 1, v, sizeof(v), SQLITE_TRANSIENT);
      sqlite3_bind_int64(st, 2, 0);
      sqlite3_bind_int64(st, 3, static_cast<int64_t>(k.id));
      if (sqlite3_step(st) != SQLITE_DONE) state.SkipWithError(sqlite3_errmsg(db));
      sqlite3_reset(st);
    }
    sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(kKeyframes));
  state.SetLabel(v1 ? "version 1: keyframes rows rewritten" : "version 2: worlds rows");
}
BENCHMARK(BM_StoreCorrection)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MinTime(3.0);

}  // namespace
