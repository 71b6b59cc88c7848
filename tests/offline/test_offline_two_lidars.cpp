// End to end with two lidars: a short simulated sequence from a 16-ring spinning lidar and a forward
// Livox-like rosette (slict_sim --second-lidar rosette, config/sim_2lidar.yaml) through slict_offline's
// pipeline, scored against the simulator's ground truth and against the same bag with lidar 0 alone.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "slict/offline/pipeline.hpp"

namespace slict {
namespace {

namespace fs = std::filesystem;

const fs::path kDir = fs::path(SLICT_TEST_TMP_DIR) / "offline" / "two_lidars";

offline::OfflineRequest request(const std::string& config, const std::string& tag) {
  offline::OfflineRequest r;
  r.config_path = std::string(SLICT_SOURCE_DIR) + "/config/" + config;
  r.input = (kDir / "seq.bag").string();
  r.ground_truth = (kDir / "seq.gt.tum").string();
  r.out_dir = (kDir / tag).string();
  r.progress = false;
  r.write_map = false;
  return r;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(OfflineTwoLidars, SpinningPlusRosetteMeetsTheAteBoundAndIsNoWorseThanOne) {
  fs::remove_all(kDir);  // the keyframe store refuses to overwrite an earlier run's keyframes
  fs::create_directories(kDir);
  const std::string cmd = std::string(SLICT_SIM_BIN) + " --quiet --scenario urban_loop --second-lidar rosette" +
                          " --duration 6 --out " + (kDir / "seq.bag").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;

  auto two = offline::run_offline(request("sim_2lidar.yaml", "two"));
  ASSERT_TRUE(two.ok()) << two.error().to_string();
  EXPECT_EQ(two->scans, 60u);
  ASSERT_TRUE(two->evaluated) << two->eval_error;
  EXPECT_LT(two->ate_rmse_m, 0.05);  // the issue's urban_loop bound

  // The rosette's points went into the bundles: lidar 1 emitted points, and at most the first and the
  // last bundle (its frames start half a sweep after lidar 0's) went without it.
  const std::string report = read_text(kDir / "two" / "report.json");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(report, m, std::regex(R"(lidar 1: scans (\d+) accepted (\d+).*?points (\d+) emitted (\d+).*?bundles missed (\d+))")))
      << report;
  EXPECT_GE(std::stoul(m[2].str()), 55u);
  EXPECT_GT(std::stoul(m[4].str()), 300000u);
  EXPECT_EQ(m[3].str(), m[4].str());  // every point emitted
  EXPECT_LE(std::stoul(m[5].str()), 2u);

  // The same bag with lidar 0 alone (sim.yaml has no /lidar1/points).
  auto one = offline::run_offline(request("sim.yaml", "one"));
  ASSERT_TRUE(one.ok()) << one.error().to_string();
  ASSERT_TRUE(one->evaluated) << one->eval_error;
  EXPECT_LT(two->ate_rmse_m, one->ate_rmse_m + 0.01) << "two lidars " << two->ate_rmse_m << " m, one "
                                                      << one->ate_rmse_m << " m";
}

}  // namespace
}  // namespace slict
