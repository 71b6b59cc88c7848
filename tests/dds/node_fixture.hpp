#pragma once
// What the multi-process DDS tests share: the executables under test, simulated sequences, slict_offline
// as the reference, a listener for the components' outputs, and the summary lines the executables print.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "domains.hpp"
#include "process.hpp"
#include "slict/dds/convert.hpp"
#include "slict/dds/endpoint.hpp"
#include "slict/dds/executor.hpp"
#include "slict/dds/keyframe_codec.hpp"
#include "slict/dds/service.hpp"
#include "slict/eval/evaluation.hpp"
#include "slict/interfaces/trajectory_io.hpp"

namespace slict::test {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

inline std::string config_path(const std::string& name) { return std::string(SLICT_SOURCE_DIR) + "/config/" + name; }
/// An empty folder test_tmp/dds/TAG (emptied if it exists). ctest runs every test in a process of its own and
/// several at once, so a TAG shared by the tests of one suite (a SetUpTestSuite folder) must carry the pid.
inline fs::path tmp_dir(const std::string& tag) {
  const fs::path d = fs::path(SLICT_TEST_TMP_DIR) / "dds" / tag;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// tmp_dir(TAG_PID) for this process; the TAG_N folders of processes no longer running are removed first, so
/// repeated runs do not pile them up on the disk (a fleet run leaves more than 1 GB).
inline fs::path process_tmp_dir(const std::string& tag) {
  const fs::path root = fs::path(SLICT_TEST_TMP_DIR) / "dds";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() <= tag.size() + 1 || name.compare(0, tag.size() + 1, tag + "_") != 0) continue;
    const std::string n = name.substr(tag.size() + 1);
    if (n.empty() || n.find_first_not_of("0123456789") != std::string::npos || n.size() > 9) continue;
    const auto pid = static_cast<pid_t>(std::stol(n));
    if (pid != getpid() && ::kill(pid, 0) != 0 && errno == ESRCH) fs::remove_all(e.path(), ec);
  }
  return tmp_dir(tag + "_" + std::to_string(getpid()));
}

struct Sequence {
  std::string bag, gt;
};

inline Sequence simulate(const std::string& scenario, double seconds, const fs::path& dir, const std::string& extra = "") {
  Sequence s{(dir / "seq.bag").string(), (dir / "seq.gt.tum").string()};
  const std::string cmd = std::string(SLICT_SIM_BIN) + " --quiet --scenario " + scenario + " --duration " +
                          std::to_string(seconds) + " --out " + s.bag + " --gt " + s.gt + " " + extra;
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return s;
}

/// One 30 m block driven around twice at 10 m/s (the loop-closure scenario of tests/offline).
inline std::string block_loop_scenario(const fs::path& dir) {
  const fs::path path = dir / "block_loop.yaml";
  std::ofstream(path) << "name: block_loop\n"
                         "world: {kind: urban, urban: {blocks_x: 1, blocks_y: 1, block_size: 30}}\n"
                         "trajectory: {platform: car, lane_offset: 2, speed: 10}\n";
  return path.string();
}

inline void run_offline(const Sequence& s, const fs::path& out, const std::vector<std::string>& extra) {
  std::string cmd = std::string(SLICT_OFFLINE_BIN) + " --quiet --config " + config_path("sim.yaml") + " --input " +
                    s.bag + " --out " + out.string() + " --no-map";
  for (const std::string& e : extra) cmd += " " + e;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

inline std::vector<StampedPose> read_tum(const fs::path& p) {
  auto t = read_trajectory(p.string(), TrajectoryFormat::kTum);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().to_string());
  return t.ok() ? *t : std::vector<StampedPose>{};
}

inline double ate(const std::vector<StampedPose>& est, const std::string& gt) {
  auto e = eval::evaluate(est, read_tum(gt), eval::EvalOptions{});
  EXPECT_TRUE(e.ok()) << (e.ok() ? "" : e.error().to_string());
  return e.ok() ? e->ate.translation_m.rmse : 1e9;
}

/// The log from its summary line (the line starting with `prefix`) on, or a note that it has none.
inline std::string summary_of(const std::string& log, const std::string& prefix) {
  const size_t at = log.rfind("\n" + prefix);
  if (at != std::string::npos) return log.substr(at + 1);
  return log.rfind(prefix, 0) == 0 ? log : "(no line starting with '" + prefix + "' in the log)";
}

/// The first number after `key` in the line starting with `prefix`, e.g. ("map server:", "corrections applied").
inline long summary_number(const std::string& log, const std::string& prefix, const std::string& before_key) {
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) != 0) continue;
    const std::regex re("(\\d+) " + before_key);
    std::smatch m;
    if (std::regex_search(line, m, re)) return std::stol(m[1]);
  }
  return -1;
}

/// Subscribes to the components' outputs on a domain (odometry, keyframes, acknowledgements, corrections) and
/// counts / keeps them (on its own executor thread).
class Listener {
 public:
  explicit Listener(uint32_t domain) {
    dds::ParticipantOptions o;
    o.domain = domain;
    o.name = "test_listener";
    auto p = dds::Participant::create(o);
    EXPECT_TRUE(p.ok());
    participant_ = *p;
    auto e = dds::Executor::create(participant_);
    EXPECT_TRUE(e.ok());
    executor_ = std::move(*e);
    auto odom = dds::Reader<dds::OdometryDds>::create(*participant_, "rt/slict/odometry", dds::QosProfile::kKeyframes);
    auto kf = dds::Reader<dds::KeyframeDds>::create(*participant_, "rt/slict/keyframes", dds::QosProfile::kKeyframes);
    auto ack = dds::Reader<dds::KeyframeAckDds>::create(*participant_, "rt/slict/keyframe_acks", dds::QosProfile::kKeyframes);
    auto corr = dds::Reader<dds::CorrectionDds>::create(*participant_, "rt/slict/corrected_poses",
                                                        dds::QosProfile::kCorrections);
    EXPECT_TRUE(odom.ok() && kf.ok() && ack.ok() && corr.ok());
    odometry_ = std::move(*odom);
    keyframes_ = std::move(*kf);
    acks_ = std::move(*ack);
    corrections_ = std::move(*corr);
    EXPECT_TRUE(executor_->add_reader(odometry_.handle(), [this] {
      odometry_.take([this](const dds::OdometryDds& m) {
        auto pose = dds::odometry_pose(m);
        std::lock_guard<std::mutex> lock(mutex_);
        if (pose.ok()) poses_.push_back(*pose);
      });
    }).ok());
    EXPECT_TRUE(executor_->add_reader(keyframes_.handle(), [this] {
      keyframes_.take([this](const dds::KeyframeDds& m) {
        ++keyframe_count_;
        std::lock_guard<std::mutex> lock(mutex_);
        keyframe_ids_.insert(m.keyframe_id);
        keyframe_keys_.insert({m.robot_id, m.keyframe_id});
      });
    }).ok());
    EXPECT_TRUE(executor_->add_reader(acks_.handle(), [this] {
      acks_.take([this](const dds::KeyframeAckDds& a) {
        std::lock_guard<std::mutex> lock(mutex_);
        acked_ids_[a.acknowledger].insert(a.keyframe_id);
      });
    }).ok());
    EXPECT_TRUE(executor_->add_reader(corrections_.handle(), [this] {
      corrections_.take([this](const dds::CorrectionDds& m) {
        auto c = dds::from_dds(m);
        EXPECT_TRUE(c.ok());
        std::lock_guard<std::mutex> lock(mutex_);
        if (c.ok()) corrections_by_id_[c->sequence] = *c;
      });
    }).ok());
    EXPECT_TRUE(executor_->start().ok());
  }
  ~Listener() { executor_->stop(); }
  std::vector<StampedPose> poses() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return poses_;
  }
  size_t odometry_count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return poses_.size();
  }
  /// Keyframe samples heard (copies included).
  size_t keyframe_count() const { return keyframe_count_; }
  /// Keyframes heard (robot and id; a re-sent copy counts once).
  size_t distinct_keyframes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return keyframe_keys_.size();
  }
  /// Ids of the keyframes heard, and of those a map server (or `by`) acknowledged (rt/slict/keyframe_acks).
  std::set<uint64_t> keyframe_ids() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return keyframe_ids_;
  }
  std::set<uint64_t> acked_ids(dds::Acknowledger by = dds::Acknowledger::kMapServer) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = acked_ids_.find(static_cast<uint8_t>(by));
    return it == acked_ids_.end() ? std::set<uint64_t>{} : it->second;
  }
  /// Every correction heard on rt/slict/corrected_poses, by id.
  std::map<uint64_t, Correction> corrections() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return corrections_by_id_;
  }
  /// Waits (bounded) until `pred()` holds; false on timeout.
  template <class F>
  static bool wait_until(F&& pred, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!pred()) {
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(50ms);
    }
    return true;
  }
  /// Waits until the odometry count stops growing for `quiet` (bounded by `timeout`).
  void wait_settled(std::chrono::milliseconds quiet, std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    size_t last = odometry_count() + keyframe_count();
    auto since = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(100ms);
      const size_t now = odometry_count() + keyframe_count();
      if (now != last) {
        last = now;
        since = std::chrono::steady_clock::now();
      } else if (std::chrono::steady_clock::now() - since >= quiet) {
        return;
      }
    }
  }
  const dds::Participant& participant() const { return *participant_; }

  /// Waits (bounded) until the map server holds every keyframe this listener saw and its corrections have
  /// stopped changing for `quiet`: the loop server and the map server have caught up with the odometry.
  void wait_map_server_caught_up(std::chrono::milliseconds quiet, std::chrono::milliseconds timeout) const {
    using Client = dds::ServiceClient<dds::GetMapStatsRequestDds, dds::GetMapStatsResponseDds>;
    auto client = Client::create(*participant_, "/slict/get_map_stats");
    EXPECT_TRUE(client.ok());
    if (!client.ok() || !(*client)->wait_for_service(Duration::seconds(10))) return;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    long last = -1;
    auto since = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() < deadline) {
      dds::GetMapStatsRequestDds req{};
      req.robot_id = 0xFFFFFFFFu;
      uint64_t keyframes = 0, corrections = 0;
      const Status s = (*client)->call(req, [&](const dds::GetMapStatsResponseDds& r) {
        keyframes = r.keyframes;
        corrections = r.corrections_applied;
      }, Duration::seconds(5));
      if (s.ok() && keyframes >= distinct_keyframes()) {
        if (static_cast<long>(corrections) != last) {
          last = static_cast<long>(corrections);
          since = std::chrono::steady_clock::now();
        } else if (std::chrono::steady_clock::now() - since >= quiet) {
          return;
        }
      }
      std::this_thread::sleep_for(500ms);
    }
    ADD_FAILURE() << "the map server did not catch up within the bound";
  }

 private:
  std::shared_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Executor> executor_;
  dds::Reader<dds::OdometryDds> odometry_;
  dds::Reader<dds::KeyframeDds> keyframes_;
  dds::Reader<dds::KeyframeAckDds> acks_;
  dds::Reader<dds::CorrectionDds> corrections_;
  mutable std::mutex mutex_;
  std::vector<StampedPose> poses_;
  std::set<uint64_t> keyframe_ids_;
  std::set<std::pair<uint32_t, uint64_t>> keyframe_keys_;  // robot, id
  std::map<uint8_t, std::set<uint64_t>> acked_ids_;  // by KeyframeAck_::acknowledger
  std::map<uint64_t, Correction> corrections_by_id_;
  std::atomic<size_t> keyframe_count_{0};
};

/// argv of a component executable on `domain` with config/sim.yaml.
inline std::vector<std::string> node_argv(const char* bin, uint32_t domain, const fs::path& out,
                                          const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a{bin, "--config", config_path("sim.yaml"), "--domain", std::to_string(domain)};
  if (!out.empty()) {
    a.push_back("--out");
    a.push_back(out.string());
  }
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

/// How much slower than the normal build the processes run: SLICT_TEST_TIME_SCALE (a number >= 1; unset: 1).
/// scripts/sanitize.sh sets it for the sanitizer builds, whose every process runs several times slower, so that
/// the stop bounds below, which hold the normal build to a prompt stop, mean the same there.
inline double time_scale() {
  const char* v = std::getenv("SLICT_TEST_TIME_SCALE");
  if (v == nullptr || *v == '\0') return 1.0;
  char* end = nullptr;
  const double s = std::strtod(v, &end);
  if (end == v || *end != '\0' || !std::isfinite(s) || s < 1.0) {
    ADD_FAILURE() << "SLICT_TEST_TIME_SCALE='" << v << "' is not a number >= 1";
    return 1.0;
  }
  return s;
}

/// `d` stretched by time_scale(): a wall-clock bound that means in a sanitizer build what `d` means in the normal one.
inline std::chrono::milliseconds scaled(std::chrono::milliseconds d) {
  return std::chrono::milliseconds(static_cast<int64_t>(static_cast<double>(d.count()) * time_scale()));
}

/// SIGINT, then the exit within `bound` (times time_scale()); returns the log.
inline std::string stop(Child& c, std::chrono::milliseconds bound = 2500ms) {
  bound = scaled(bound);
  const auto t0 = std::chrono::steady_clock::now();
  c.signal(SIGINT);
  const auto rc = c.wait(bound + 5000ms);
  const auto took = std::chrono::steady_clock::now() - t0;
  EXPECT_TRUE(rc.has_value()) << c.log_path() << " did not stop";
  if (rc) {
    EXPECT_EQ(*rc, 0) << c.log();
  }
  EXPECT_LT(took, bound) << c.log_path() << " took " << std::chrono::duration<double>(took).count() << " s to stop";
  return c.log();
}

}  // namespace slict::test
