// Every file under config/ loads with the options type it is for, and writes back to YAML that
// loads to the same effective configuration.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <memory>
#include <numbers>

#include "slict/app/system_options.hpp"
#include "slict/interfaces/options_yaml.hpp"
#if defined(SLICT_HAVE_SIM) && __has_include("slict/sim/scenario.hpp")
#include "slict/sim/cli.hpp"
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

TEST(Config, NoShippedFileCapsTheSolveByWallClock) {
  // odometry.max_solve_time is the real-time option: with it on, a loaded machine gives another trajectory.
  EXPECT_EQ(app::SystemOptions{}.odometry.max_solve_time, Duration());
  for (const auto& file : config_files()) {
    if (file.parent_path().filename() != "config") continue;
    SCOPED_TRACE(file.string());
    app::SystemOptions o;
    const Status s = load_options_from_file(file.string(), o);
    ASSERT_TRUE(s.ok()) << s.error().to_string();
    EXPECT_EQ(o.odometry.max_solve_time, Duration());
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

app::SystemOptions load_shipped(const std::string& name) {
  app::SystemOptions o;
  const Status s = load_options_from_file(std::string(SLICT_SOURCE_DIR) + "/config/" + name, o);
  EXPECT_TRUE(s.ok()) << s.error().to_string();
  return o;
}

TEST(Config, NtuViralHasTheDatasetsTopicsExtrinsicsAndStampConvention) {
  const app::SystemOptions o = load_shipped("ntuviral.yaml");
  ASSERT_EQ(o.sensors.lidars.size(), 2u);
  const LidarOptions& horz = o.sensors.lidars[0];
  const LidarOptions& vert = o.sensors.lidars[1];
  EXPECT_EQ(horz.topic, "/os1_cloud_node1/points");
  EXPECT_EQ(vert.topic, "/os1_cloud_node2/points");
  EXPECT_EQ(o.sensors.imu.topic, "/imu/imu");
  EXPECT_EQ(o.sensors.primary_lidar, 0);
  // lidar_horz.yaml: identity rotation, the lidar 5 cm behind and 5.5 cm above the VN100.
  EXPECT_LT((horz.T_body_lidar.p - Eigen::Vector3d(-0.05, 0.0, 0.055)).norm(), 1e-12);
  EXPECT_LT(horz.T_body_lidar.q.angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
  // lidar_vert.yaml: the vertical lidar's spin axis (z) along body +y, its x along body -x, 0.55 m behind.
  const Eigen::Matrix3d R = vert.T_body_lidar.R();
  EXPECT_LT((R * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_LT((R * Eigen::Vector3d::UnitX() + Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT((vert.T_body_lidar.p - Eigen::Vector3d(-0.55, 0.03, 0.05)).norm(), 1e-12);
  for (const LidarOptions& l : o.sensors.lidars) {
    // End-stamped headers, t counted from the sweep start (the original SLICT's MergeLidar).
    EXPECT_EQ(l.stamp_position, StampPosition::kEnd);
    EXPECT_EQ(l.time_reference, PointTimeReference::kSweepStart);
    EXPECT_EQ(l.time_field, "t");
    EXPECT_EQ(l.rings, 16);
    EXPECT_EQ(l.sweep_period, Duration::milliseconds(100));
  }
  EXPECT_EQ(o.sensors.imu.rate_hz, 385.0);
}

TEST(Config, NewerCollegeExtrinsicComposesTheOusterFrames) {
  const app::SystemOptions o = load_shipped("newer_college.yaml");
  ASSERT_EQ(o.sensors.lidars.size(), 1u);
  const LidarOptions& l = o.sensors.lidars[0];
  EXPECT_EQ(l.topic, "/os1_cloud_node/points");
  EXPECT_EQ(o.sensors.imu.topic, "/os1_cloud_node/imu");
  // OS1 gen 1: lidar_to_sensor = {Rz(pi), z 36.18 mm}, imu_to_sensor = {I, (6.253, -11.775, 7.645) mm}.
  const Pose T_sensor_lidar(Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ())),
                            Eigen::Vector3d(0.0, 0.0, 0.03618));
  const Pose T_sensor_imu(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.006253, -0.011775, 0.007645));
  const Pose T_imu_lidar = T_sensor_imu.inverse() * T_sensor_lidar;
  EXPECT_LT((l.T_body_lidar.p - T_imu_lidar.p).norm(), 1e-9);
  EXPECT_LT(l.T_body_lidar.q.angularDistance(T_imu_lidar.q), 1e-9);
  // The original SLICT's oxford.yaml (Newer College) has the same, rounded to 0.1 mm.
  EXPECT_LT((l.T_body_lidar.p - Eigen::Vector3d(-0.0063, 0.0118, 0.0285)).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_EQ(l.stamp_position, StampPosition::kStart);
  EXPECT_EQ(l.time_reference, PointTimeReference::kRelative);
  EXPECT_EQ(l.spin_direction, SpinDirection::kClockwise);
  EXPECT_EQ(l.rings, 64);
  EXPECT_EQ(o.sensors.imu.rate_hz, 100.0);
}

#ifdef SLICT_SIM_SCENARIOS
/// The sensors slict_sim's calibration file holds for these flags.
SensorOptions simulator_calibration(const std::vector<std::string>& flags) {
  auto cli = sim::parse_cli(flags);
  EXPECT_TRUE(cli.ok()) << cli.error().to_string();
  auto scenario = sim::resolve_scenario(*cli);
  EXPECT_TRUE(scenario.ok()) << scenario.error().to_string();
  return sim::calibration_of(*scenario);
}

TEST(Config, SimFilesHoldTheSimulatorsCalibration) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"sim.yaml", {}},
      {"sim_2lidar.yaml", {"--second-lidar", "rosette"}},
  };
  for (const auto& [file, flags] : cases) {
    SCOPED_TRACE(file);
    SensorOptions calib = simulator_calibration(flags);
    app::SystemOptions shipped = load_shipped(file);
    EXPECT_EQ(options_to_yaml(shipped.sensors), options_to_yaml(calib));
  }
  EXPECT_EQ(load_shipped("sim_2lidar.yaml").sensors.lidars.at(1).kind, LidarKind::kSolidState);
}
#endif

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
