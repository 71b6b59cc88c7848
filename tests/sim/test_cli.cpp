// slict_sim's command line: flags, their errors, the scenario they select, the shipped scenario
// files, and the binary's exit status.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "sim_test_util.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/sim/cli.hpp"

namespace slict::sim {
namespace {

Result<CliOptions> parse(std::vector<std::string> args) { return parse_cli(args); }

TEST(SimCli, FlagsSelectAndAdjustTheScenario) {
  auto cli = parse({"--scenario", "forest", "--seed", "7", "--duration=12.5", "--imu-rate", "400", "--lidar-rings",
                    "32", "--lidars", "2", "--format", "mcap", "--out", "/tmp/x/run.mcap", "--set",
                    "trajectory.speed=1.2", "--no-noise"});
  ASSERT_TRUE(cli.ok()) << cli.error().to_string();
  auto s = resolve_scenario(*cli);
  ASSERT_TRUE(s.ok()) << s.error().to_string();
  EXPECT_EQ(s->name, "forest");
  EXPECT_EQ(s->seed, 7);
  EXPECT_EQ(s->duration, Duration::seconds(12.5));
  EXPECT_EQ(s->sensors.imu.rate_hz, 400.0);
  ASSERT_EQ(s->sensors.lidars.size(), 2U);
  EXPECT_EQ(s->sensors.lidars[1].topic, "/lidar1/points");
  EXPECT_EQ(s->sensors.lidars[0].rings, 32);
  EXPECT_EQ(s->sensors.lidars[1].rings, 32);
  EXPECT_EQ(s->trajectory.speed, 1.2);
  EXPECT_EQ(s->sensors.lidars[0].range_noise, 0.0);
  EXPECT_EQ(s->sensors.imu.gyro_noise, 0.0);
  const SequenceOutput out = resolve_output(*cli, *s);
  EXPECT_EQ(out.format, BagFormat::kMcap);
  EXPECT_EQ(out.ground_truth_path, "/tmp/x/run.gt.tum");
  EXPECT_EQ(out.calibration_path, "/tmp/x/run.calib.yaml");
  EXPECT_EQ(out.scenario_path, "/tmp/x/run.scenario.yaml");
}

TEST(SimCli, DefaultsFollowTheScenarioAndTheExtension) {
  auto cli = parse({"--out", "seq.mcap"});
  ASSERT_TRUE(cli.ok());
  auto s = resolve_scenario(*cli);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->name, "urban_loop");
  EXPECT_EQ(resolve_output(*cli, *s).format, BagFormat::kMcap);
  auto plain = parse({});
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(resolve_output(*plain, *s).bag_path, "urban_loop.bag");
}

TEST(SimCli, SecondLidarRosetteAndSetOnTheAddedLidar) {
  auto cli = parse({"--second-lidar", "rosette", "--set", "sensors.lidars.1.point_rate=50000"});
  ASSERT_TRUE(cli.ok()) << cli.error().to_string();
  auto s = resolve_scenario(*cli);
  ASSERT_TRUE(s.ok()) << s.error().to_string();
  ASSERT_EQ(s->sensors.lidars.size(), 2U);
  const SimLidarOptions& spin = s->sensors.lidars[0];
  const SimLidarOptions& rosette = s->sensors.lidars[1];
  EXPECT_EQ(spin.model, LidarModel::kSpinning);
  EXPECT_EQ(rosette.model, LidarModel::kRosette);
  EXPECT_EQ(rosette.layout, PointLayout::kLivox);
  EXPECT_EQ(rosette.topic, "/lidar1/points");
  EXPECT_EQ(rosette.point_rate, 50000.0);  // --set reached the lidar --second-lidar added
  EXPECT_EQ(rosette.phase.ns(), spin.sweep_period().ns() / 2);
  // Boresight (lidar x) 10 deg below the body x axis.
  const Eigen::Vector3d boresight = rosette.T_body_lidar.q * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::asin(-boresight.z()) * 180.0 / std::numbers::pi, 10.0, 1e-9);
  const SensorOptions calib = calibration_of(*s);
  ASSERT_EQ(calib.lidars.size(), 2U);
  EXPECT_EQ(calib.lidars[1].kind, LidarKind::kSolidState);
  EXPECT_EQ(calib.lidars[1].time_field, "offset_time");
  EXPECT_EQ(calib.lidars[0].time_field, "t");

  // --lidars 2 alone keeps the vertical spinning lidar; --set on lidar 1 works there too.
  auto vertical = parse({"--lidars", "2", "--set", "sensors.lidars.1.rings=8"});
  ASSERT_TRUE(vertical.ok());
  auto v = resolve_scenario(*vertical);
  ASSERT_TRUE(v.ok()) << v.error().to_string();
  ASSERT_EQ(v->sensors.lidars.size(), 2U);
  EXPECT_EQ(v->sensors.lidars[1].model, LidarModel::kSpinning);
  EXPECT_EQ(v->sensors.lidars[1].rings, 8);
  EXPECT_EQ(v->sensors.lidars[0].rings, 16);

  auto contradiction = parse({"--second-lidar", "rosette", "--lidars", "1"});
  ASSERT_TRUE(contradiction.ok());
  auto c = resolve_scenario(*contradiction);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("--second-lidar"), std::string::npos) << c.error().message;
  auto one = parse({"--set", "sensors.lidars.1.rings=8"});
  ASSERT_TRUE(one.ok());
  auto o = resolve_scenario(*one);
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.error().message.find("sensors.lidars.1"), std::string::npos) << o.error().message;
}

TEST(SimCli, BadFlagsAreNamed) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--bogus", "1"}, "unknown flag --bogus"},
      {{"--seed"}, "--seed: 1 required"},
      {{"--seed", "x1"}, "--seed: Value x1 not in range"},
      {{"--duration", "-3"}, "--duration: Value -3 not in range"},
      {{"--lidars", "3"}, "--lidars: Value 3 not in range 1 to 2"},
      {{"--second-lidar", "solid"}, "--second-lidar: solid not in {vertical,rosette}"},
      {{"--format", "db3"}, "--format: db3 not in {bag,mcap}"},
      {{"--set", "novalue"}, "--set:"},
      {{"stray"}, "unexpected argument 'stray'"},
  };
  for (const auto& [args, message] : cases) {
    auto cli = parse(args);
    ASSERT_FALSE(cli.ok()) << args[0];
    EXPECT_NE(cli.error().message.find(message), std::string::npos) << cli.error().message;
  }
  auto unknown = parse({"--scenario", "mars"});
  ASSERT_TRUE(unknown.ok());
  auto s = resolve_scenario(*unknown);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("unknown scenario 'mars'"), std::string::npos);
  auto bad_key = parse({"--set", "trajectory.sped=3"});
  ASSERT_TRUE(bad_key.ok());
  auto s2 = resolve_scenario(*bad_key);
  ASSERT_FALSE(s2.ok());
  EXPECT_NE(s2.error().message.find("trajectory.sped"), std::string::npos) << s2.error().message;
}

TEST(SimCli, ShippedScenarioFilesAreTheBuiltInScenarios) {
  for (const std::string& name : scenario_names()) {
    SCOPED_TRACE(name);
    const std::string path = std::string(SLICT_SOURCE_DIR) + "/config/sim/" + name + ".yaml";
    ScenarioOptions file;
    const Status st = load_options_from_file(path, file);
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    auto preset = preset_scenario(name);
    ASSERT_TRUE(preset.ok());
    EXPECT_EQ(options_to_yaml(file), options_to_yaml(*preset));
  }
}

TEST(SimCli, ScenarioFilesDescribeOwnRigs) {
  // A user's rig: a Livox-like lidar tilted down, a box in an empty world, a waypoint route.
  const std::string yaml = R"(name: my_rig
duration: 2
world:
  kind: empty
  primitives:
    - {shape: box, center: [10, 0, 1], size: [1, 3, 1]}
trajectory:
  platform: handheld
  waypoints: [0, 0, 5, 0]
  closed: false
sensors:
  lidars:
    - {topic: /livox/lidar, model: rosette, layout: livox, T_body_lidar: {translation: [0, 0, 0.1], rotation: [0, 0.0871557, 0, 0.9961947]}}
  imu: {rate_hz: 250}
)";
  ScenarioOptions s;
  const Status st = load_options_from_string(yaml, s, "test");
  ASSERT_TRUE(st.ok()) << st.error().to_string();
  auto sim = Simulation::create(s);
  ASSERT_TRUE(sim.ok()) << sim.error().to_string();
  const SimSweep sweep = (*sim)->sweep(0, 5);
  EXPECT_GT(sweep.cloud.size(), 5000U);  // the box ahead and the ground
  EXPECT_EQ(calibration_of(s).lidars[0].kind, LidarKind::kSolidState);
  EXPECT_EQ(calibration_of(s).lidars[0].time_field, "offset_time");
}

int run(const std::string& args, std::string& output) { return testing::run_sim_binary(args, output); }

TEST(SimCli, TheBinaryExitsNonZeroWithAMessageOnBadFlags) {
  std::string out;
  EXPECT_NE(run("--lidars 5", out), 0);
  EXPECT_NE(out.find("--lidars: Value 5 not in range 1 to 2"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run("--help", out), 0);
  EXPECT_NE(out.find("--scenario"), std::string::npos);
  out.clear();
  const std::string dir = std::string(SLICT_TEST_TMP_DIR) + "/sim_cli";
  std::filesystem::create_directories(dir);
  EXPECT_EQ(run("--scenario corridor --duration 0.5 --quiet --out " + dir + "/c.bag", out), 0) << out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/c.gt.tum"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/c.calib.yaml"));
  out.clear();
  EXPECT_NE(run("--scenario corridor --duration 0.5 --quiet --out /nonexistent_dir/c.bag", out), 0);
  EXPECT_NE(out.find("/nonexistent_dir"), std::string::npos) << out;
}

}  // namespace
}  // namespace slict::sim
