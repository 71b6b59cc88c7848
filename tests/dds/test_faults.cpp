// Sensor faults over DDS: slict_play --fault (tools/play/src/faults.hpp) plays a simulated sequence into a
// slict_odometry process with a lidar that stops and resumes, IMU gaps, clock jumps, and duplicated and
// swapped samples. Each fault must be counted in the odometry's summary line (what a user sees when it
// stops), in the numbers slict_play injected, with a message naming it; the processes finish within their
// bounds; every scan is either processed (a pose in --out odometry.tum) or counted as dropped with its reason;
// every keyframe the odometry made is in the store of the slict_map_server beside it (the default delivery:
// kept until acknowledged), none lost or unacknowledged; and the trajectory stays near the ground truth where
// the fault leaves the motion observable.
#include <regex>

#include "node_fixture.hpp"
#include "slict/mapping/keyframe_store.hpp"

namespace slict::test {
namespace {

constexpr double kSeconds = 12.0;  // 120 scans at 10 Hz, 2401 IMU samples at 200 Hz
constexpr long kScans = 120, kImu = 2401;

/// The numbers matched by `pattern`'s groups in the first line of `log` starting with `prefix`; empty if none.
std::vector<long> numbers(const std::string& log, const std::string& prefix, const std::string& pattern) {
  std::istringstream in(log);
  std::string line;
  const std::regex re(pattern);
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) != 0) continue;
    std::smatch m;
    if (!std::regex_search(line, m, re)) break;
    std::vector<long> out;
    for (size_t i = 1; i < m.size(); ++i) out.push_back(std::stol(m[i]));
    return out;
  }
  ADD_FAILURE() << "no '" << pattern << "' in the line '" << prefix << "...' of\n" << log;
  return std::vector<long>(8, -1);
}

/// What slict_play injected: {withheld, shifted, duplicated, swapped} of clouds then of IMU samples.
struct Injected {
  long withheld[2], shifted[2], duplicated[2], swapped[2];  // [0] clouds, [1] imu
};
Injected injected(const std::string& play_log) {
  const auto v = numbers(play_log, "slict_play: faults injected:",
                         "clouds (\\d+) withheld, (\\d+) shifted, (\\d+) duplicated, (\\d+) swapped; imu (\\d+) withheld, "
                         "(\\d+) shifted, (\\d+) duplicated, (\\d+) swapped");
  Injected i{};
  for (int k = 0; k < 2; ++k) {
    i.withheld[k] = v[size_t(4 * k)];
    i.shifted[k] = v[size_t(4 * k + 1)];
    i.duplicated[k] = v[size_t(4 * k + 2)];
    i.swapped[k] = v[size_t(4 * k + 3)];
  }
  return i;
}

/// The odometry's counts, from its summary line.
struct Counted {
  long scans = 0, clouds = 0, imu = 0, out_of_order_clouds = 0, out_of_order_imu = 0, duplicate_clouds = 0,
       duplicate_imu = 0, lidar_gaps = 0, imu_gaps = 0, clock_jumps = 0, bundles = 0, skipped = 0, scans_duplicate = 0,
       scans_early = 0, scans_late = 0, imu_duplicate = 0, imu_late = 0, imu_early = 0, imu_expired = 0;
};
Counted counted(const std::string& log) {
  const std::string p = "odometry (robot 0):";
  Counted c;
  c.scans = numbers(log, p, "^odometry \\(robot 0\\): (\\d+) scans")[0];
  auto v = numbers(log, p, "received (\\d+) clouds, (\\d+) imu; bad 0 clouds, 0 imu; out of order (\\d+) clouds, (\\d+) "
                           "imu; duplicate (\\d+) clouds, (\\d+) imu; (\\d+) lidar gaps, (\\d+) imu gaps");
  c.clouds = v[0], c.imu = v[1], c.out_of_order_clouds = v[2], c.out_of_order_imu = v[3], c.duplicate_clouds = v[4];
  c.duplicate_imu = v[5], c.lidar_gaps = v[6], c.imu_gaps = v[7];
  c.clock_jumps = numbers(log, p, "(\\d+) clock jumps")[0];
  v = numbers(log, p, "sync: (\\d+) bundles .* (\\d+) skipped without imu; scans dropped (\\d+) duplicate, (\\d+) early, "
                      "with late points (\\d+); imu dropped (\\d+) duplicate, (\\d+) late, (\\d+) early, (\\d+) expired");
  c.bundles = v[0], c.skipped = v[1], c.scans_duplicate = v[2], c.scans_early = v[3], c.scans_late = v[4];
  c.imu_duplicate = v[5], c.imu_late = v[6], c.imu_early = v[7], c.imu_expired = v[8];
  return c;
}

struct FaultRun {
  std::string play_log, odometry_log;
  Injected injected{};
  Counted counted;
  std::vector<StampedPose> poses;  // the odometry's --out odometry.tum: one pose per processed scan
  long keyframes = 0;              // made by the odometry (its summary)
  std::set<uint64_t> stored;       // the ids in the map server's store afterwards
};

class DdsFaults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per test process: ctest runs this suite's tests in parallel processes, and tmp_dir() empties
    // the folder it makes, so a shared one lost the other process's logs mid-run.
    dir_ = new fs::path(process_tmp_dir("faults"));
    seq_ = new Sequence(simulate("urban_loop", kSeconds, *dir_));
  }
  static void TearDownTestSuite() {
    delete seq_;
    delete dir_;
  }

  /// slict_play --fault ... into slict_odometry and a slict_map_server with a store on `domain`; all stopped
  /// within their bounds; every keyframe made is stored, none lost or left unacknowledged.
  static FaultRun run(uint32_t domain, const std::string& tag, const std::vector<std::string>& faults) {
    const fs::path dir = *dir_ / tag;
    fs::create_directories(dir);
    FaultRun r;
    Listener listener(domain);
    const std::string store = (dir / "map.db").string();
    Child map(node_argv(SLICT_MAP_SERVER_BIN, domain, {}, {"--store", store, "--snapshot-period", "0"}),
              (dir / "map.log").string());
    Child odometry(node_argv(SLICT_ODOMETRY_BIN, domain, dir / "odometry", {"--sensor-qos", "playback"}),
                   (dir / "odometry.log").string());
    std::vector<std::string> argv = {SLICT_PLAY_BIN, seq_->bag, "--domain", std::to_string(domain), "--rate", "2",
                                     "--wait-for-subscribers", "1", "--quiet"};
    for (const std::string& f : faults) {
      argv.push_back("--fault");
      argv.push_back(f);
    }
    Child play(argv, (dir / "play.log").string());
    EXPECT_EQ(play.wait(120s).value_or(-1), 0) << play.log();
    r.play_log = play.log();
    listener.wait_settled(2s, 120s);
    r.odometry_log = stop(odometry);
    const std::string map_log = stop(map);
    r.injected = injected(r.play_log);
    r.counted = counted(r.odometry_log);
    r.poses = read_tum(dir / "odometry" / "odometry.tum");
    // Nothing lost up to the store: every keyframe made is in it.
    r.keyframes = summary_number(r.odometry_log, "odometry (robot 0):", "keyframes");
    EXPECT_GT(r.keyframes, 0) << r.odometry_log;
    EXPECT_EQ(summary_number(r.odometry_log, "odometry (robot 0):", "lost"), 0) << r.odometry_log;
    EXPECT_EQ(summary_number(r.odometry_log, "odometry (robot 0):", "unacknowledged"), 0) << r.odometry_log;
    EXPECT_EQ(summary_number(map_log, "map server:", "bad keyframes"), 0) << map_log;
    auto contents = mapping::read_keyframe_store(store);
    EXPECT_TRUE(contents.ok()) << (contents.ok() ? "" : contents.error().to_string());
    if (contents.ok()) {
      EXPECT_TRUE(contents->problems.empty()) << contents->problems.front();
      for (const auto& k : contents->keyframes) r.stored.insert(k.keyframe.id);
    }
    EXPECT_EQ(static_cast<long>(r.stored.size()), r.keyframes) << "keyframes made vs stored";
    EXPECT_EQ(r.stored, listener.keyframe_ids());
    std::printf("%s: %ld keyframes made, %zu in the map server's store\n", tag.c_str(), r.keyframes, r.stored.size());
    return r;
  }

  /// The ground truth with the fault's stamp shifts, so that it is stamped as the odometry saw the data.
  static std::vector<StampedPose> truth(double jump_at = 0, double jump = 0) {
    std::vector<StampedPose> gt = read_tum(seq_->gt);
    if (jump != 0) {
      const Time t0 = gt.front().stamp;
      for (StampedPose& p : gt) {
        if ((p.stamp - t0).seconds() >= jump_at - 1e-9) p.stamp = p.stamp + Duration::seconds(jump);
      }
    }
    return gt;
  }
  static double ate_of(const std::vector<StampedPose>& est, const std::vector<StampedPose>& gt) {
    auto e = eval::evaluate(est, gt, eval::EvalOptions{});
    EXPECT_TRUE(e.ok()) << (e.ok() ? "" : e.error().to_string());
    return e.ok() ? e->ate.translation_m.rmse : 1e9;
  }

  static inline fs::path* dir_ = nullptr;
  static inline Sequence* seq_ = nullptr;
};

TEST_F(DdsFaults, ALidarThatStopsAndResumesIsCountedAndTheImuCarriesTheMotionAcross) {
  const FaultRun r = run(test_domain(10), "lidar_stop", {"lidar-stop:4:6"});
  EXPECT_EQ(r.injected.withheld[0], 20);
  EXPECT_EQ(r.counted.clouds, kScans - 20);
  EXPECT_EQ(r.counted.imu, kImu);
  EXPECT_EQ(r.counted.lidar_gaps, 1);
  EXPECT_NE(r.odometry_log.find("/lidar0/points: no scan for 2.1"), std::string::npos) << r.odometry_log;
  // Every scan that arrived was processed.
  EXPECT_EQ(r.counted.bundles, kScans - 20);
  EXPECT_EQ(r.counted.skipped, 0);
  EXPECT_EQ(static_cast<long>(r.poses.size()), kScans - 20);
  const double ate = ate_of(r.poses, truth());
  std::printf("lidar stop 4-6 s: ATE %.4f m over %zu poses\n", ate, r.poses.size());
  EXPECT_LT(ate, 0.02);  // measured 0.0053 m (0.0035 m without the fault; 0.118 m before the IMU across a
                        // pause went into the bundle)
}

TEST_F(DdsFaults, ALidarThatStopsForGoodIsCountedAtTheEnd) {
  // No scan from 8 s on while the IMU goes on to 12 s: no later scan shows the pause, the stop does.
  const FaultRun r = run(test_domain(18), "lidar_stops_for_good", {"lidar-stop:8:100"});
  const long withheld = r.injected.withheld[0];
  EXPECT_GE(withheld, 40);  // every scan from 8 s of data on
  EXPECT_EQ(r.counted.clouds, kScans - withheld);
  EXPECT_EQ(r.counted.imu, kImu);
  EXPECT_EQ(r.counted.lidar_gaps, 1);
  EXPECT_NE(r.odometry_log.find("/lidar0/points: no scan for 4."), std::string::npos) << r.odometry_log;
  EXPECT_NE(r.odometry_log.find("to the end of the IMU data (the lidar stopped)"), std::string::npos) << r.odometry_log;
  // Every scan that arrived was processed.
  EXPECT_EQ(r.counted.bundles, kScans - withheld);
  EXPECT_EQ(r.counted.skipped, 0);
  EXPECT_EQ(static_cast<long>(r.poses.size()), kScans - withheld);
  // A run whose lidar goes on to the end counts none at the end (the clock-jump and duplicate runs below
  // expect 0 lidar gaps).
}

TEST_F(DdsFaults, ImuGapsAreCountedAndScansWithoutImuAreSkippedAndCounted) {
  const FaultRun r = run(test_domain(11), "imu_gaps", {"imu-gap:3:0.2", "imu-gap:7:2"});
  EXPECT_EQ(r.injected.withheld[1], 40 + 400);
  EXPECT_EQ(r.counted.imu, kImu - 440);
  EXPECT_EQ(r.counted.clouds, kScans);
  EXPECT_EQ(r.counted.imu_gaps, 2);
  EXPECT_NE(r.odometry_log.find("imu gaps (longest 2.005 s)"), std::string::npos) << r.odometry_log;
  // Every scan is processed (a pose) or skipped for want of IMU (counted), none lost.
  EXPECT_EQ(r.counted.bundles, kScans);
  EXPECT_GT(r.counted.skipped, 0);
  EXPECT_EQ(static_cast<long>(r.poses.size()) + r.counted.skipped, kScans);
  const double ate = ate_of(r.poses, truth());
  std::printf("imu gaps 0.2 s and 2 s: ATE %.4f m over %zu poses, %ld scans skipped\n", ate, r.poses.size(),
              r.counted.skipped);
  EXPECT_LT(ate, 0.3);  // measured 0.132 m: the motion of the 21 skipped scans is the lidar's alone
}

// A step of the sensors' clock (every stamp from some instant on shifted, the data itself without a break) is
// taken out of the stamps (odometry/node/src/clock_steps.hpp): both streams' steps are counted and named, every
// scan is processed, and the trajectory holds across the step. What the odometry publishes keeps the stamps as
// the sensors gave them, so it is compared with the ground truth shifted the same way.
TEST_F(DdsFaults, ClockJumpsForwardAndBackwardAreTakenOutAndNothingIsLost) {
  struct Case {
    const char* tag;
    double at, jump;
    long shifted_clouds;  // the clouds recorded at `at` s and later (a sweep ends at its cloud's record time)
    const char* imu_step;
    const char* lidar_step;
  };
  for (const Case& c : {Case{"jump_forward", 5, 10, 71, "10.005", "10.1"}, Case{"jump_backward", 6, -10, 61, "-9.995", "-9.9"}}) {
    SCOPED_TRACE(c.tag);
    const std::string fault = "clock-jump:" + std::to_string(int(c.at)) + ":" + std::to_string(int(c.jump));
    const FaultRun r = run(test_domain(12), c.tag, {fault});
    EXPECT_EQ(r.injected.shifted[0], c.shifted_clouds);
    EXPECT_EQ(r.counted.clouds, kScans);
    EXPECT_EQ(r.counted.imu, kImu);
    EXPECT_EQ(r.counted.clock_jumps, 2);  // the IMU's step and the lidar's, each taken out
    // The summary names the first and the last problem: the two steps, in the order their samples arrived.
    EXPECT_NE(r.odometry_log.find(std::string("/imu/data: stamps jumped ") + c.imu_step), std::string::npos)
        << r.odometry_log;
    EXPECT_NE(r.odometry_log.find(std::string("/lidar0/points: stamps jumped ") + c.lidar_step), std::string::npos)
        << r.odometry_log;
    EXPECT_NE(r.odometry_log.find("a clock step: taken out"), std::string::npos) << r.odometry_log;
    EXPECT_NE(r.odometry_log.find(" 0 not encodable"), std::string::npos) << r.odometry_log;  // keyframes restamped
    // Nothing left behind: no gap, nothing early, late or duplicate; every scan a bundle with its IMU.
    EXPECT_EQ(r.counted.lidar_gaps, 0);
    EXPECT_EQ(r.counted.imu_gaps, 0);
    EXPECT_EQ(r.counted.scans_early + r.counted.scans_late + r.counted.scans_duplicate, 0);
    EXPECT_EQ(r.counted.imu_late + r.counted.imu_early + r.counted.imu_duplicate, 0);
    EXPECT_EQ(r.counted.bundles, kScans);
    EXPECT_EQ(r.counted.skipped, 0);
    EXPECT_EQ(static_cast<long>(r.poses.size()), kScans);
    // The published stamps step once, by the clock's step (to a scan period); with the step undone the poses
    // are those of the unshifted ground truth at the right instants.
    std::vector<StampedPose> poses = r.poses;
    size_t k = 1;
    while (k < poses.size() && std::abs((poses[k].stamp - poses[k - 1].stamp).seconds()) < 5) ++k;
    ASSERT_LT(k, poses.size()) << "the published stamps do not step";
    EXPECT_NEAR((poses[k].stamp - poses[k - 1].stamp).seconds(), c.jump + 0.1, 0.1);
    for (size_t i = k; i < poses.size(); ++i) poses[i].stamp = poses[i].stamp - Duration::seconds(c.jump);
    for (size_t i = k; i < poses.size(); ++i) ASSERT_GT(poses[i].stamp, poses[i - 1].stamp);
    const double ate = ate_of(poses, truth());
    std::printf("%s: ATE %.4f m over %zu poses\n", c.tag, ate, r.poses.size());
    EXPECT_LT(ate, 0.02);
  }
}

TEST_F(DdsFaults, DuplicatedAndSwappedSamplesAreCountedAndNothingIsLost) {
  const FaultRun r =
      run(test_domain(13), "duplicates", {"duplicate-imu:50", "duplicate-cloud:7", "swap-imu:40", "swap-cloud:9"});
  for (int k = 0; k < 2; ++k) {
    EXPECT_GT(r.injected.duplicated[k], 0);
    EXPECT_GT(r.injected.swapped[k], 0);
  }
  EXPECT_EQ(r.counted.clouds, kScans + r.injected.duplicated[0]);
  EXPECT_EQ(r.counted.imu, kImu + r.injected.duplicated[1]);
  // Every extra copy is dropped as a duplicate, by the sensor merge or by the synchroniser.
  EXPECT_EQ(r.counted.duplicate_clouds + r.counted.scans_duplicate, r.injected.duplicated[0]);
  EXPECT_EQ(r.counted.duplicate_imu + r.counted.imu_duplicate, r.injected.duplicated[1]);
  // Every swapped sample arrives after a later one: out of order (a copy of it as well, when it was duplicated).
  EXPECT_GE(r.counted.out_of_order_clouds, r.injected.swapped[0]);
  EXPECT_LE(r.counted.out_of_order_clouds, r.injected.swapped[0] + r.injected.duplicated[0]);
  EXPECT_GE(r.counted.out_of_order_imu, r.injected.swapped[1]);
  EXPECT_LE(r.counted.out_of_order_imu, r.injected.swapped[1] + r.injected.duplicated[1]);
  EXPECT_NE(r.odometry_log.find("arrived after a later one (reordered)"), std::string::npos) << r.odometry_log;
  EXPECT_EQ(r.counted.lidar_gaps, 0);  // a reordered scan leaves no gap
  EXPECT_EQ(r.counted.clock_jumps, 0);
  // Reordered within the merge's window: nothing late, every scan processed, the trajectory as without faults.
  EXPECT_EQ(r.counted.scans_late + r.counted.imu_late, 0);
  EXPECT_EQ(r.counted.bundles, kScans);
  EXPECT_EQ(static_cast<long>(r.poses.size()), kScans);
  EXPECT_LT(ate_of(r.poses, truth()), 0.02);
}

}  // namespace
}  // namespace slict::test
