// Every file under config/ loads with the options type it is for, and writes back to YAML that
// loads to the same effective configuration.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <memory>

#include "slict/app/system_options.hpp"
#include "slict/interfaces/options_yaml.hpp"
#if defined(SLICT_HAVE_SIM) && __has_include("slict/sim/scenario.hpp")
#include "slict/sim/scenario.hpp"
#define SLICT_SIM_SCENARIOS 1
#endif

namespace slict {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> config_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(SLICT_SOURCE_DIR) / "config")) {
    if (e.is_regular_file() && (e.path().extension() == ".yaml" || e.path().extension() == ".yml")) {
      files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// The options type a file under config/ is an instance of, by its folder.
std::unique_ptr<Options> options_for(const fs::path& file) {
  const std::string folder = file.parent_path().filename().string();
#ifdef SLICT_SIM_SCENARIOS
  if (folder == "sim") return std::make_unique<sim::ScenarioOptions>();
#endif
  if (folder == "config") return std::make_unique<app::SystemOptions>();
  return nullptr;
}

TEST(Config, EveryShippedFileLoadsAndRoundTrips) {
  const auto files = config_files();
  ASSERT_FALSE(files.empty());
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    auto options = options_for(file);
    ASSERT_NE(options, nullptr) << "no options type is known for files in " << file.parent_path();
    const Status s = load_options_from_file(file.string(), *options);
    ASSERT_TRUE(s.ok()) << s.error().to_string();
    const std::string yaml = options_to_yaml(*options);
    auto again = options_for(file);
    const Status s2 = load_options_from_string(yaml, *again, file.string() + " (rewritten)");
    ASSERT_TRUE(s2.ok()) << s2.error().to_string() << "\n" << yaml;
    EXPECT_EQ(options_to_yaml(*again), yaml);
  }
}

TEST(Config, KittiExtrinsicIsTheInverseOfThePublishedCalibration) {
  app::SystemOptions o;
  const Status s = load_options_from_file(std::string(SLICT_SOURCE_DIR) + "/config/kitti.yaml", o);
  ASSERT_TRUE(s.ok()) << s.error().to_string();
  // calib_imu_to_velo.txt: X_velo = R X_imu + T, so the IMU origin is at T in the Velodyne frame.
  const Pose T_velo_imu = o.sensors.lidars[0].T_body_lidar.inverse();
  EXPECT_NEAR((T_velo_imu.p - Eigen::Vector3d(-8.086759e-01, 3.195559e-01, -7.997231e-01)).norm(), 0.0, 1e-6);
  EXPECT_EQ(o.sensors.lidars[0].missing_time, MissingPointTime::kAzimuth);
}

TEST(Config, ReadmeListsEveryKeyAsTheCodeDescribesIt) {
  std::ifstream in(std::string(SLICT_SOURCE_DIR) + "/config/README.md");
  ASSERT_TRUE(in) << "config/README.md is missing";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const std::string begin = "<!-- reference begin -->\n", end = "<!-- reference end -->";
  const auto b = text.find(begin), e = text.find(end);
  ASSERT_TRUE(b != std::string::npos && e != std::string::npos && e > b);
  app::SystemOptions defaults;
  EXPECT_EQ(text.substr(b + begin.size(), e - b - begin.size()), options_reference_markdown(defaults))
      << "regenerate the table in config/README.md with `slict_config reference`";
}

}  // namespace
}  // namespace slict
