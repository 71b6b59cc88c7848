// Degenerate geometry end to end: short simulated sequences (made by slict_sim, as a user makes them)
// through slict_offline's pipeline. In the featureless corridor the lidar cannot see motion along x: the
// estimator must report it and let the IMU carry that direction, staying near the ground truth; in the
// urban loop nothing is degenerate. And gravity's direction in the map frame, estimated from the turns.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "slict/interfaces/options_yaml.hpp"
#include "slict/interfaces/trajectory_io.hpp"
#include "slict/offline/pipeline.hpp"

namespace slict {
namespace {

namespace fs = std::filesystem;

struct SimRun {
  offline::OfflineSummary summary;
  std::vector<std::vector<std::string>> scans;  // scans.csv rows (header first)
  std::vector<StampedPose> truth;               // the simulator's body trajectory
};

SimRun simulate_and_run(const std::string& scenario, double seconds, const std::string& tag,
                        const std::string& sim_flags = "", const std::vector<std::string>& overrides = {}) {
  SimRun run;
  const fs::path dir = fs::path(SLICT_TEST_TMP_DIR) / "degeneracy" / tag;
  fs::remove_all(dir);  // a keyframe store is never overwritten
  fs::create_directories(dir);
  const std::string bag = (dir / "seq.bag").string(), gt = (dir / "seq.gt.tum").string();
  const std::string cmd = std::string(SLICT_SIM_BIN) + " --quiet --scenario " + scenario + " --duration " +
                          std::to_string(seconds) + " --out " + bag + " --gt " + gt + " " + sim_flags;
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  offline::OfflineRequest r;
  r.config_path = std::string(SLICT_SOURCE_DIR) + "/config/sim.yaml";
  r.input = bag;
  r.ground_truth = gt;
  r.out_dir = (dir / "run").string();
  r.progress = false;
  r.write_map = false;
  for (const std::string& o : overrides) {
    auto parsed = OptionOverride::parse(o);
    EXPECT_TRUE(parsed.ok()) << o;
    if (parsed.ok()) r.overrides.push_back(*parsed);
  }
  auto truth = read_trajectory(gt, TrajectoryFormat::kTum);
  EXPECT_TRUE(truth.ok()) << gt;
  if (truth.ok()) run.truth = *truth;
  auto summary = offline::run_offline(r);
  EXPECT_TRUE(summary.ok()) << summary.error().to_string();
  if (!summary.ok()) return run;
  run.summary = *summary;
  std::ifstream in(dir / "run" / "scans.csv");
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    run.scans.push_back(fields);
  }
  return run;
}

size_t column(const SimRun& run, const std::string& name) {
  const auto& header = run.scans.front();
  return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
}

/// The largest error of the scans' positions against the truth in y and z (the corridor's lateral and vertical
/// directions), both taken from their first pose: the estimate starts at the origin, the truth where the
/// simulator put the body.
Eigen::Vector2d largest_lateral_vertical_error(const SimRun& run) {
  const size_t t = column(run, "t"), px = column(run, "px");
  Eigen::Vector2d worst = Eigen::Vector2d::Zero();
  const Eigen::Vector3d truth0 = run.truth.front().pose.p;
  for (size_t i = 1; i < run.scans.size(); ++i) {
    const Time stamp = Time::from_seconds(std::stod(run.scans[i][t]));
    const auto it = std::lower_bound(run.truth.begin(), run.truth.end(), stamp,
                                     [](const StampedPose& a, Time b) { return a.stamp < b; });
    if (it == run.truth.end()) continue;
    const Eigen::Vector3d est(std::stod(run.scans[i][px]), std::stod(run.scans[i][px + 1]),
                              std::stod(run.scans[i][px + 2]));
    const Eigen::Vector3d err = est - (it->pose.p - truth0);
    worst = worst.cwiseMax(Eigen::Vector2d(std::abs(err.y()), std::abs(err.z())));
  }
  return worst;
}

TEST(DegeneracySim, CorridorIsReportedAlongItsAxisAndTheImuCarriesIt) {
  const SimRun run = simulate_and_run("corridor", 8.0, "corridor8");
  ASSERT_TRUE(run.summary.evaluated);
  ASSERT_GT(run.scans.size(), 70u);
  // Every solved scan: one degenerate direction (or, before the floor is mapped, more), the weakest
  // along the corridor (x), with a small share of the lidar's translation information.
  const size_t n_dir = column(run, "degenerate_directions"), dx = column(run, "dx"), share = column(run, "info0");
  // Row 1 is scan 0: it starts the map, so nothing is associated and nothing analysed.
  EXPECT_EQ(run.scans[1][column(run, "associated")], "0");
  size_t along_x = 0;
  for (size_t i = 2; i < run.scans.size(); ++i) {
    EXPECT_GE(std::stoi(run.scans[i][n_dir]), 1) << "scan " << run.scans[i][0];
    EXPECT_LT(std::stod(run.scans[i][share]), 0.02);
    if (std::abs(std::stod(run.scans[i][dx])) > 0.99) ++along_x;
  }
  EXPECT_GT(static_cast<double>(along_x), 0.9 * static_cast<double>(run.scans.size() - 2));
  EXPECT_GE(run.summary.degenerate_scans, run.scans.size() - 2);
  // The observed directions hold: measured (8 s, 6.8 m walked) 3 mm laterally and 21 mm vertically; 67 mm
  // vertically without the static start's accelerometer bias along gravity (initialization.hpp).
  const Eigen::Vector2d yz = largest_lateral_vertical_error(run);
  std::printf("corridor 8 s: ATE %.4f m, largest lateral error %.4f m, vertical %.4f m\n", run.summary.ate_rmse_m,
              yz.x(), yz.y());
  EXPECT_LT(yz.x(), 0.02);
  EXPECT_LT(yz.y(), 0.045);
  // Along the axis the IMU dead-reckons, and its error over 6 s of walking is chance: ATE 0.022-0.057 m in the
  // versions measured; 0.39 m when the degeneracy is only reported.
  EXPECT_LT(run.summary.ate_rmse_m, 0.1);
}

/// Surfel associations of the run (every depth), from its report.json.
long associations(const std::string& tag) {
  std::ifstream in(fs::path(SLICT_TEST_TMP_DIR) / "degeneracy" / tag / "run" / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in, nullptr, false);
  if (report.is_discarded() || !report.contains("associations_per_depth")) return -1;
  long n = 0;
  for (const auto& v : report["associations_per_depth"]) n += v.get<long>();
  return n;
}

TEST(DegeneracySim, InACorridorEveryPassingScaleHoldsTheWeakDirectionsBetterThanTheFinestAlone) {
  // odometry.degenerate_keep_all (on in every shipped configuration): while the window is degenerate the
  // association keeps every passing scale, not only the finest (config/sim.yaml's keep: finest). Measured on
  // this 12 s corridor: ATE 0.151 m against 0.439 m, 5.2x the associations (session 8, before the static
  // start's accelerometer bias: 0.059 against 0.108 m).
  const SimRun all = simulate_and_run("corridor", 12.0, "corridor12_all");
  const SimRun finest = simulate_and_run("corridor", 12.0, "corridor12_finest", "", {"odometry.degenerate_keep_all=false"});
  ASSERT_TRUE(all.summary.evaluated && finest.summary.evaluated);
  EXPECT_GT(all.summary.degenerate_scans, 100u);
  EXPECT_EQ(all.summary.degenerate_scans, finest.summary.degenerate_scans);
  const long n_all = associations("corridor12_all"), n_finest = associations("corridor12_finest");
  std::printf("corridor 12 s: every scale while degenerate ATE %.4f m (%ld associations), finest %.4f m (%ld)\n",
              all.summary.ate_rmse_m, n_all, finest.summary.ate_rmse_m, n_finest);
  EXPECT_GT(n_finest, 0);
  EXPECT_GT(n_all, 3 * n_finest);
  EXPECT_LT(all.summary.ate_rmse_m, 0.75 * finest.summary.ate_rmse_m);
}

TEST(DegeneracySim, UrbanLoopIsNotDegenerate) {
  const SimRun run = simulate_and_run("urban_loop", 8.0, "urban8");
  ASSERT_TRUE(run.summary.evaluated);
  ASSERT_GT(run.scans.size(), 70u);
  EXPECT_EQ(run.summary.degenerate_scans, 0u);
  // The weakest direction keeps a share well above the threshold (0.02): measured at least 0.11.
  const size_t share = column(run, "info0");
  EXPECT_EQ(run.scans[1][column(run, "associated")], "0");  // scan 0 starts the map
  for (size_t i = 2; i < run.scans.size(); ++i) EXPECT_GT(std::stod(run.scans[i][share]), 0.05) << run.scans[i][0];
  EXPECT_LT(run.summary.ate_rmse_m, 0.05);
}

/// The true accelerometer bias (slict_sim --imu-truth) at the sample nearest to t (s).
Eigen::Vector3d true_accel_bias(const fs::path& csv, double t) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  double best_dt = 1e9;
  while (std::getline(in, line)) {
    double v[7];
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6]) != 7) continue;
    if (std::abs(v[0] - t) < best_dt) {
      best_dt = std::abs(v[0] - t);
      best = Eigen::Vector3d(v[4], v[5], v[6]);
    }
  }
  return best;
}

TEST(GravityTiltSim, AStaticStartsAccelerometerBiasIsFoundOnceTheCarTurns) {
  // A static start cannot tell a horizontal accelerometer bias from a tilt: the first attitude, and the
  // map made from it, carry b / g of tilt. With gravity's direction estimated in the map frame
  // (odometry.gravity_tilt_sigma), the turns of the urban loop separate the two and the bias estimate
  // reaches the simulator's; with gravity held along the map's -z it cannot (measured on this 30 s run:
  // 2.1 and 12.4 mm/s^2 horizontal bias error at the end, ATE 0.0044 and 0.0123 m).
  const fs::path dir = fs::path(SLICT_TEST_TMP_DIR) / "degeneracy";
  SimRun est = simulate_and_run("urban_loop", 30.0, "tilt_estimated", "--seed 2 --imu-truth " + (dir / "tilt_estimated" / "bias.csv").string());
  SimRun held = simulate_and_run("urban_loop", 30.0, "tilt_held", "--seed 2 --imu-truth " + (dir / "tilt_held" / "bias.csv").string(),
                                 {"odometry.gravity_tilt_sigma=0"});
  ASSERT_TRUE(est.summary.evaluated && held.summary.evaluated);
  double err[2];
  int k = 0;
  for (const SimRun* run : {&est, &held}) {
    const auto& last = run->scans.back();
    const Eigen::Vector3d ba(std::stod(last[column(*run, "bax")]), std::stod(last[column(*run, "bay")]),
                             std::stod(last[column(*run, "baz")]));
    const Eigen::Vector3d truth = true_accel_bias(dir / (k == 0 ? "tilt_estimated" : "tilt_held") / "bias.csv",
                                                  std::stod(last[column(*run, "t")]));
    ASSERT_GT(truth.head<2>().norm(), 0.01);  // a bias a static start cannot see
    err[k++] = (ba - truth).head<2>().norm();
  }
  std::printf("horizontal accel bias error at the end: estimated tilt %.4f, held %.4f m/s^2; ATE %.4f / %.4f m\n",
              err[0], err[1], est.summary.ate_rmse_m, held.summary.ate_rmse_m);
  EXPECT_LT(err[0], 0.005);
  EXPECT_GT(err[1], 2.0 * err[0]);
  EXPECT_LT(est.summary.ate_rmse_m, held.summary.ate_rmse_m);
  EXPECT_LT(est.summary.ate_rmse_m, 0.02);
}

}  // namespace
}  // namespace slict
