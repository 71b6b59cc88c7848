// The same data and configuration give the same trajectory on an idle and on a loaded machine: one
// simulated bag through slict_offline's pipeline twice, config/sim.yaml as shipped (loop closure on), the
// second run while a spinning thread keeps a core busy; the written trajectories must be byte-identical.
// Under load the scheduling differs (TBB splits work differently, solves take longer in wall time), so any
// result that depends on timing or on the order of a parallel sum shows up here.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "sim_sequence.hpp"
#include "slict/offline/pipeline.hpp"

namespace slict {
namespace {

namespace fs = std::filesystem;
using test::Sequence;
using test::simulate;

/// Keeps one core busy while it lives.
class BusyCore {
 public:
  BusyCore()
      : spinner_([this] {
          volatile double x = 1.0;
          while (!stop_.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
        }) {}
  ~BusyCore() {
    stop_.store(true);
    spinner_.join();
  }
  BusyCore(const BusyCore&) = delete;
  BusyCore& operator=(const BusyCore&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::thread spinner_;
};

offline::OfflineRequest request(const Sequence& s, const std::string& tag) {
  offline::OfflineRequest r;
  r.config_path = std::string(SLICT_SOURCE_DIR) + "/config/sim.yaml";
  r.input = s.bag;
  r.out_dir = (fs::path(SLICT_TEST_TMP_DIR) / "offline" / "repeatable" / tag).string();
  r.progress = false;
  r.write_map = false;
  return r;
}

std::string contents(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  EXPECT_TRUE(in) << file;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The first line where two texts differ, for the failure message.
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream ia(a), ib(b);
  std::string la, lb;
  for (size_t line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(ia, la));
    const bool more_b = static_cast<bool>(std::getline(ib, lb));
    if (!more_a && !more_b) return "none";
    if (la != lb || more_a != more_b) {
      return "line " + std::to_string(line) + ":\n  idle:   " + (more_a ? la : "<end>") +
             "\n  loaded: " + (more_b ? lb : "<end>");
    }
  }
}

TEST(OfflineRepeatable, AnIdleAndALoadedRunWriteTheSameTrajectories) {
  const Sequence seq = simulate("urban_loop", 10.0, "repeatable");
  auto idle = offline::run_offline(request(seq, "idle"));
  ASSERT_TRUE(idle.ok()) << idle.error().to_string();
  Result<offline::OfflineSummary> loaded = make_error(ErrorCode::kFailed, "not run");
  {
    const BusyCore busy;
    loaded = offline::run_offline(request(seq, "loaded"));
  }
  ASSERT_TRUE(loaded.ok()) << loaded.error().to_string();
  // Loop closure ran its registrations (the parallel ICP sums) in both.
  EXPECT_TRUE(idle->loop.enabled);
  EXPECT_GT(idle->loop.registrations, 0u);
  EXPECT_EQ(loaded->loop.registrations, idle->loop.registrations);
  EXPECT_GT(idle->keyframes, 3u);
  for (const char* f : {"odometry.tum", "keyframes.tum", "trajectory.tum"}) {
    SCOPED_TRACE(f);
    const std::string a = contents(fs::path(request(seq, "idle").out_dir) / f);
    const std::string b = contents(fs::path(request(seq, "loaded").out_dir) / f);
    EXPECT_FALSE(a.empty());
    EXPECT_TRUE(a == b) << "first difference at " << first_difference(a, b);
  }
  std::printf("repeatable, 10 s: %zu scans, %zu keyframes, %zu registrations; %.1f s idle, %.1f s loaded\n",
              idle->scans, idle->keyframes, idle->loop.registrations, idle->processing_s, loaded->processing_s);
}

}  // namespace
}  // namespace slict
