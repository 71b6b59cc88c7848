#include "slict/sim/cli.hpp"

#include <filesystem>
#include <functional>
#include <iomanip>
#include <sstream>

namespace slict::sim {
namespace {

template <class T>
CLI::Option* add_optional(CLI::App& app, const std::string& flag, std::optional<T>& into, const std::string& help) {
  return app.add_option_function<T>(flag, [&into](const T& v) { into = v; }, help);
}

/// A flag taking one of `choices` by name (the error lists them).
template <class E>
CLI::Option* add_choice(CLI::App& app, const std::string& flag, const std::vector<std::pair<std::string, E>>& choices,
                        std::function<void(E)> set, const std::string& help) {
  std::vector<std::string> names;
  for (const auto& c : choices) names.push_back(c.first);
  return app
      .add_option_function<std::string>(
          flag,
          [choices, set](const std::string& v) {
            for (const auto& [name, value] : choices) {
              if (name == v) set(value);
            }
          },
          help)
      ->check(CLI::IsMember(names));
}

std::string stem_of(const std::string& path) {
  const std::filesystem::path p(path);
  return (p.parent_path() / p.stem()).string();
}

std::string scenario_list() {
  std::string out;
  for (const std::string& n : scenario_names()) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

void add_cli_options(CLI::App& app, CliOptions& o) {
  app.description(
      "slict_sim: makes a simulated lidar-inertial sequence: a ROS 1 bag or MCAP file with sensor_msgs/PointCloud2\n"
      "(/lidar0/points, /lidar1/points) and sensor_msgs/Imu (/imu/data), the body (IMU) ground truth in TUM format at\n"
      "the IMU rate, the sensor calibration (SensorOptions YAML) and the effective scenario YAML (written beside the\n"
      "output as <out stem>.scenario.yaml).");
  app.add_option("--scenario", o.scenario, "built-in scenario (" + scenario_list() + ") or a scenario YAML file")
      ->type_name("NAME|FILE")
      ->capture_default_str();
  add_optional(app, "--seed", o.seed, "seed of the world layout, motion and noise [scenario's]")
      ->check(CLI::Range(0, 2147483647));
  add_optional(app, "--duration", o.duration, "seconds of data [scenario's, 60]")->check(CLI::Range(0.5, 86400.0));
  add_optional(app, "--imu-rate", o.imu_rate, "IMU rate in Hz [scenario's, 200]")->check(CLI::Range(10.0, 2000.0));
  add_optional(app, "--lidar-rings", o.lidar_rings, "rings of every spinning lidar [16]")->check(CLI::Range(1, 256));
  add_optional(app, "--lidars", o.lidars, "1: lidar 0 only; 2: add lidar 1 (--second-lidar, vertical by default)")
      ->check(CLI::Range(1, 2));
  add_choice<SecondLidar>(app, "--second-lidar", {{"vertical", SecondLidar::kVertical}, {"rosette", SecondLidar::kRosette}},
                          [&o](SecondLidar v) { o.second_lidar = v; },
                          "lidar 1 for --lidars 2 (implied): vertical (spinning on its side, like NTU VIRAL) or rosette "
                          "(forward-looking Livox Mid-40-like, offset_time) [vertical]");
  add_choice<LidarModel>(app, "--lidar-model", {{"spinning", LidarModel::kSpinning}, {"rosette", LidarModel::kRosette}},
                         [&o](LidarModel v) { o.lidar_model = v; }, "spinning or rosette (Livox-like), for every lidar");
  add_choice<PointLayout>(app, "--layout",
                          {{"ouster", PointLayout::kOuster},
                           {"velodyne", PointLayout::kVelodyne},
                           {"livox", PointLayout::kLivox},
                           {"hesai", PointLayout::kHesai},
                           {"no_time", PointLayout::kNoTime}},
                          [&o](PointLayout v) { o.layout = v; },
                          "PointCloud2 fields: ouster (t uint32 ns, default), velodyne (time float32 s), livox "
                          "(offset_time uint32 ns), hesai (timestamp float64 absolute s), no_time");
  add_choice<BagFormat>(app, "--format", {{"bag", BagFormat::kRosbag1}, {"mcap", BagFormat::kMcap}},
                        [&o](BagFormat v) { o.format = v; },
                        "ROS 1 bag v2.0 or MCAP (ros2 profile, CDR) [from --out's extension, else bag]");
  add_choice<io::Compression>(app, "--compression",
                              {{"none", io::Compression::kNone},
                               {"bz2", io::Compression::kBz2},
                               {"lz4", io::Compression::kLz4},
                               {"zstd", io::Compression::kZstd}},
                              [&o](io::Compression v) { o.compression = v; },
                              "none, bz2 or lz4 (bag); none, lz4 or zstd (mcap) [none]");
  app.add_option("--out", o.out, "the bag or MCAP file [<scenario>.bag or .mcap]")->type_name("PATH");
  app.add_option("--gt", o.gt, "ground truth, TUM [<out stem>.gt.tum]")->type_name("PATH");
  app.add_option("--calib", o.calib, "calibration YAML [<out stem>.calib.yaml]")->type_name("PATH");
  app.add_option("--imu-truth", o.imu_truth,
                 "also write the true IMU biases at every IMU sample (CSV t,bgx,bgy,bgz,bax,bay,baz; t in s, true clock)")
      ->type_name("PATH");
  cli::add_set(app, o.overrides,
               "override a scenario key, e.g. --set trajectory.speed=12 (repeatable); applied after --lidars, so "
               "--set sensors.lidars.1.KEY=V adjusts the added lidar");
  app.add_option("--robots", o.robots,
                 "robots in one world: N > 1 writes DIR/robot<i>/sequence.* into the folder --out, robot i with seed "
                 "+ i, the same world and a start --robot-spacing m behind robot i-1 on the same route [1]")
      ->check(CLI::Range(1, 8));
  app.add_option("--robot-spacing", o.robot_spacing, "m along the route between the robots' starts [15]")
      ->check(CLI::Range(0.5, 1000.0));
  app.add_flag("--no-noise", o.no_noise, "no range noise, dropouts, IMU noise or biases");
  app.add_option("--threads", o.threads, "worker threads [all cores]")->check(CLI::Range(1, 256));
  app.add_flag("--print-scenario", o.print_scenario, "print the effective scenario YAML and exit");
  app.add_flag("--quiet", o.quiet, "no progress or summary");
}

Result<CliOptions> parse_cli(const std::vector<std::string>& args) {
  CliOptions o;
  CLI::App app{"", "slict_sim"};
  add_cli_options(app, o);
  SLICT_RETURN_IF_ERROR(cli::parse_or_error(app, args));
  return o;
}

Result<ScenarioOptions> resolve_scenario(const CliOptions& cli) {
  ScenarioOptions base;
  auto preset = preset_scenario(cli.scenario);
  if (preset.ok()) {
    base = *preset;
  } else if (std::filesystem::is_regular_file(cli.scenario)) {
    SLICT_RETURN_IF_ERROR(load_options_from_file(cli.scenario, base));
  } else {
    return preset.error().wrap("--scenario");
  }
  std::vector<SimLidarOptions>& lidars = base.sensors.lidars;
  const int count = cli.lidars ? *cli.lidars : cli.second_lidar ? 2 : 0;  // 0: as the scenario has them
  if (cli.second_lidar && count == 1) {
    return make_error(ErrorCode::kInvalidArgument, "--second-lidar: needs --lidars 2 (it adds lidar 1), not --lidars 1");
  }
  if (count == 1) lidars.resize(1);
  if (count == 2 && !lidars.empty()) {
    lidars.resize(std::min<size_t>(lidars.size(), 2));
    const bool rosette = cli.second_lidar == SecondLidar::kRosette;
    SimLidarOptions second = rosette ? rosette_lidar(lidars[0]) : vertical_lidar(lidars[0]);
    if (lidars.size() == 1) lidars.push_back(second);
    else if (cli.second_lidar) lidars[1] = second;
  }
  ScenarioOptions s;
  SLICT_RETURN_IF_ERROR(load_options_from_string(options_to_yaml(base), s, "scenario " + cli.scenario, cli.overrides));
  if (cli.seed) s.seed = *cli.seed;
  if (cli.duration) s.duration = Duration::seconds(*cli.duration);
  if (cli.imu_rate) s.sensors.imu.rate_hz = *cli.imu_rate;
  for (SimLidarOptions& l : s.sensors.lidars) {
    if (cli.lidar_model) l.model = *cli.lidar_model;
    if (cli.lidar_rings) l.rings = *cli.lidar_rings;
    if (cli.layout) l.layout = *cli.layout;
  }
  if (cli.no_noise) make_noise_free(s);
  return s;
}

SequenceOutput resolve_output(const CliOptions& cli, const ScenarioOptions& scenario) {
  SequenceOutput out;
  const bool mcap_name = std::filesystem::path(cli.out).extension() == ".mcap";
  out.format = cli.format ? *cli.format : (mcap_name ? BagFormat::kMcap : BagFormat::kRosbag1);
  out.bag_path = cli.out.empty() ? scenario.name + (out.format == BagFormat::kMcap ? ".mcap" : ".bag") : cli.out;
  out.compression = cli.compression;
  const std::string stem = stem_of(out.bag_path);
  out.ground_truth_path = cli.gt.empty() ? stem + ".gt.tum" : cli.gt;
  out.calibration_path = cli.calib.empty() ? stem + ".calib.yaml" : cli.calib;
  out.scenario_path = stem + ".scenario.yaml";
  out.imu_truth_path = cli.imu_truth;
  return out;
}

SequenceOutput robot_output(const CliOptions& cli, size_t robot) {
  SequenceOutput out;
  out.format = cli.format ? *cli.format : BagFormat::kRosbag1;
  out.compression = cli.compression;
  const std::filesystem::path dir = std::filesystem::path(cli.out) / ("robot" + std::to_string(robot));
  out.bag_path = (dir / (out.format == BagFormat::kMcap ? "sequence.mcap" : "sequence.bag")).string();
  out.ground_truth_path = (dir / "sequence.gt.tum").string();
  out.calibration_path = (dir / "sequence.calib.yaml").string();
  out.scenario_path = (dir / "sequence.scenario.yaml").string();
  return out;
}

namespace {

Status write_one(const CliOptions& cli, const ScenarioOptions& scenario, SequenceOutput out, std::ostream& log);

/// --robots N > 1: the fleet's sequences, one folder per robot.
Status run_fleet(const CliOptions& cli, const ScenarioOptions& scenario, std::ostream& log) {
  if (cli.out.empty()) return make_error(ErrorCode::kInvalidArgument, "--robots: needs --out DIR (a folder)");
  if (!cli.gt.empty() || !cli.calib.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "--gt/--calib: not with --robots (each robot's files are in its folder)");
  }
  SLICT_ASSIGN_OR_RETURN(const auto fleet, fleet_scenarios(scenario, cli.robots, cli.robot_spacing));
  if (cli.print_scenario) {
    for (ScenarioOptions s : fleet) log << "---\n" << options_to_yaml(s);
    return ok_status();
  }
  for (size_t i = 0; i < fleet.size(); ++i) {
    const SequenceOutput out = robot_output(cli, i);
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(out.bag_path).parent_path(), ec);
    if (ec) return make_error(ErrorCode::kIo, out.bag_path + ": cannot make its folder: " + ec.message());
    SLICT_RETURN_IF_ERROR(write_one(cli, fleet[i], out, log));
  }
  return ok_status();
}

}  // namespace

Status run_cli(const CliOptions& cli, std::ostream& log) {
  SLICT_ASSIGN_OR_RETURN(ScenarioOptions scenario, resolve_scenario(cli));
  if (cli.robots > 1) return run_fleet(cli, scenario, log);
  if (cli.print_scenario) {
    log << options_to_yaml(scenario);
    return ok_status();
  }
  return write_one(cli, scenario, resolve_output(cli, scenario), log);
}

namespace {

Status write_one(const CliOptions& cli, const ScenarioOptions& scenario, SequenceOutput out, std::ostream& log) {
  const bool ros1 = out.format == BagFormat::kRosbag1;
  if ((ros1 && out.compression == io::Compression::kZstd) || (!ros1 && out.compression == io::Compression::kBz2)) {
    return make_error(ErrorCode::kInvalidArgument, std::string("--compression: ") +
                                                       (ros1 ? "zstd is not a ROS 1 bag compression (none, bz2, lz4)"
                                                             : "bz2 is not an MCAP compression (none, lz4, zstd)"));
  }
  SLICT_ASSIGN_OR_RETURN(auto sim, Simulation::create(scenario));
  if (!cli.quiet) {
    out.progress = [&log](size_t done, size_t total) {
      if (done % 50 == 0 || done == total) log << "\r  sweep " << done << " / " << total << std::flush;
    };
    log << "slict_sim: scenario " << scenario.name << ", seed " << scenario.seed << ", " << scenario.duration.seconds()
        << " s, " << scenario.sensors.lidars.size() << " lidar(s), IMU " << scenario.sensors.imu.rate_hz << " Hz, "
        << sim->world().size() << " surfaces\n";
  }
  SLICT_ASSIGN_OR_RETURN(const SequenceStats stats, write_sequence(*sim, out));
  if (cli.quiet) return ok_status();
  log << "\n";
  for (size_t l = 0; l < stats.sweeps.size(); ++l) {
    const double per = stats.sweeps[l] ? static_cast<double>(stats.points[l]) / static_cast<double>(stats.sweeps[l]) : 0;
    log << "  " << scenario.sensors.lidars[l].topic << ": " << stats.sweeps[l] << " sweeps, " << std::fixed
        << std::setprecision(0) << per << " points per sweep (of " << stats.beams[l] / std::max<size_t>(1, stats.sweeps[l])
        << " beams)\n";
  }
  log << std::setprecision(2) << "  " << scenario.sensors.imu.topic << ": " << stats.imu_samples << " samples\n"
      << "  " << out.bag_path << ": " << static_cast<double>(stats.bag_bytes) / 1e6 << " MB in " << stats.total_seconds
      << " s (simulation " << stats.simulate_seconds << " s)\n"
      << "  ground truth " << out.ground_truth_path << ", calibration " << out.calibration_path << ", scenario "
      << out.scenario_path << "\n";
  return ok_status();
}

}  // namespace

}  // namespace slict::sim
