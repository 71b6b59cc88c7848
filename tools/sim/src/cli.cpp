#include "slict/sim/cli.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

namespace slict::sim {
namespace {

Error flag_error(const std::string& flag, const std::string& what) {
  return make_error(ErrorCode::kInvalidArgument, flag + ": " + what);
}

Result<int> parse_int(const std::string& flag, const std::string& text, int lo, int hi) {
  int v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return flag_error(flag, "'" + text + "' is not an integer");
  if (v < lo || v > hi) {
    return flag_error(flag, std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return v;
}

Result<double> parse_double(const std::string& flag, const std::string& text, double lo, double hi) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) {
    return flag_error(flag, "'" + text + "' is not a number");
  }
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << v << " is outside [" << lo << ", " << hi << "]";
    return flag_error(flag, os.str());
  }
  return v;
}

template <class E>
Result<E> parse_choice(const std::string& flag, const std::string& text,
                       const std::vector<std::pair<std::string, E>>& choices) {
  std::string names;
  for (const auto& [name, value] : choices) {
    if (name == text) return value;
    names += (names.empty() ? "" : ", ") + name;
  }
  return flag_error(flag, "'" + text + "' is not one of " + names);
}

/// Applies one flag with its value to `o`.
Status apply_flag(CliOptions& o, const std::string& flag, const std::string& value) {
  if (flag == "--scenario") { o.scenario = value; return ok_status(); }
  if (flag == "--out") { o.out = value; return ok_status(); }
  if (flag == "--gt") { o.gt = value; return ok_status(); }
  if (flag == "--calib") { o.calib = value; return ok_status(); }
  if (flag == "--seed") { SLICT_ASSIGN_OR_RETURN(o.seed, parse_int(flag, value, 0, 2147483647)); return ok_status(); }
  if (flag == "--duration") {
    SLICT_ASSIGN_OR_RETURN(o.duration, parse_double(flag, value, 0.5, 86400.0));
    return ok_status();
  }
  if (flag == "--imu-rate") {
    SLICT_ASSIGN_OR_RETURN(o.imu_rate, parse_double(flag, value, 10.0, 2000.0));
    return ok_status();
  }
  if (flag == "--lidar-rings") {
    SLICT_ASSIGN_OR_RETURN(o.lidar_rings, parse_int(flag, value, 1, 256));
    return ok_status();
  }
  if (flag == "--lidars") { SLICT_ASSIGN_OR_RETURN(o.lidars, parse_int(flag, value, 1, 2)); return ok_status(); }
  if (flag == "--second-lidar") {
    SLICT_ASSIGN_OR_RETURN(o.second_lidar, parse_choice<SecondLidar>(flag, value, {{"vertical", SecondLidar::kVertical},
                                                                                   {"rosette", SecondLidar::kRosette}}));
    return ok_status();
  }
  if (flag == "--threads") { SLICT_ASSIGN_OR_RETURN(o.threads, parse_int(flag, value, 1, 256)); return ok_status(); }
  if (flag == "--lidar-model") {
    SLICT_ASSIGN_OR_RETURN(o.lidar_model, parse_choice<LidarModel>(flag, value, {{"spinning", LidarModel::kSpinning},
                                                                                 {"rosette", LidarModel::kRosette}}));
    return ok_status();
  }
  if (flag == "--layout") {
    SLICT_ASSIGN_OR_RETURN(o.layout, parse_choice<PointLayout>(flag, value,
                                                               {{"ouster", PointLayout::kOuster},
                                                                {"velodyne", PointLayout::kVelodyne},
                                                                {"livox", PointLayout::kLivox},
                                                                {"hesai", PointLayout::kHesai},
                                                                {"no_time", PointLayout::kNoTime}}));
    return ok_status();
  }
  if (flag == "--format") {
    SLICT_ASSIGN_OR_RETURN(o.format, parse_choice<BagFormat>(flag, value, {{"bag", BagFormat::kRosbag1},
                                                                           {"mcap", BagFormat::kMcap}}));
    return ok_status();
  }
  if (flag == "--compression") {
    SLICT_ASSIGN_OR_RETURN(o.compression, parse_choice<io::Compression>(flag, value,
                                                                        {{"none", io::Compression::kNone},
                                                                         {"bz2", io::Compression::kBz2},
                                                                         {"lz4", io::Compression::kLz4},
                                                                         {"zstd", io::Compression::kZstd}}));
    return ok_status();
  }
  if (flag == "--set") {
    auto ov = OptionOverride::parse(value);
    if (!ov.ok()) return flag_error(flag, ov.error().message);
    o.overrides.push_back(*ov);
    return ok_status();
  }
  return make_error(ErrorCode::kInvalidArgument, "unknown flag " + flag);
}

bool is_switch(const std::string& flag) {
  return flag == "--help" || flag == "-h" || flag == "--no-noise" || flag == "--print-scenario" || flag == "--quiet";
}

std::string stem_of(const std::string& path) {
  const std::filesystem::path p(path);
  return (p.parent_path() / p.stem()).string();
}

}  // namespace

std::string usage() {
  std::ostringstream os;
  os << "Usage: slict_sim [flags]\n"
        "Makes a simulated lidar-inertial sequence: a ROS 1 bag or MCAP file with sensor_msgs/PointCloud2\n"
        "(/lidar0/points, /lidar1/points) and sensor_msgs/Imu (/imu/data), the body (IMU) ground truth in TUM\n"
        "format at the IMU rate, the sensor calibration (SensorOptions YAML) and the effective scenario YAML.\n\n"
        "Flags (--flag value or --flag=value):\n"
        "  --scenario NAME|FILE  built-in scenario (";
  for (size_t i = 0; i < scenario_names().size(); ++i) os << (i ? ", " : "") << scenario_names()[i];
  os << ") or a scenario YAML file [urban_loop]\n"
        "  --seed N              seed of the world layout, motion and noise [scenario's]\n"
        "  --duration S          seconds of data [scenario's, 60]\n"
        "  --imu-rate HZ         IMU rate, 10-2000 [scenario's, 200]\n"
        "  --lidar-rings N       rings of every spinning lidar [16]\n"
        "  --lidars 1|2          1: lidar 0 only; 2: add lidar 1 (--second-lidar, vertical by default)\n"
        "  --second-lidar M      lidar 1 for --lidars 2 (implied): vertical (spinning on its side, like NTU VIRAL)\n"
        "                        or rosette (forward-looking Livox Mid-40-like, offset_time) [vertical]\n"
        "  --lidar-model M       spinning or rosette (Livox-like), for every lidar\n"
        "  --layout L            PointCloud2 fields: ouster (t uint32 ns, default), velodyne (time float32 s),\n"
        "                        livox (offset_time uint32 ns), hesai (timestamp float64 absolute s), no_time\n"
        "  --format bag|mcap     ROS 1 bag v2.0 or MCAP (ros2 profile, CDR) [from --out's extension, else bag]\n"
        "  --compression C       none, bz2 or lz4 (bag); none, lz4 or zstd (mcap) [none]\n"
        "  --out PATH            the bag or MCAP file [<scenario>.bag or .mcap]\n"
        "  --gt PATH             ground truth, TUM [<out stem>.gt.tum]\n"
        "  --calib PATH          calibration YAML [<out stem>.calib.yaml]\n"
        "  --set KEY=VALUE       override a scenario key, e.g. --set trajectory.speed=12 (repeatable); applied\n"
        "                        after --lidars, so --set sensors.lidars.1.KEY=V adjusts the added lidar\n"
        "  --no-noise            no range noise, dropouts, IMU noise or biases\n"
        "  --threads N           worker threads [all cores]\n"
        "  --print-scenario      print the effective scenario YAML and exit\n"
        "  --quiet               no progress or summary\n"
        "  --help                this text\n"
        "The scenario YAML is also written beside the output as <out stem>.scenario.yaml.\n";
  return os.str();
}

Result<CliOptions> parse_cli(const std::vector<std::string>& args) {
  CliOptions o;
  for (size_t i = 0; i < args.size(); ++i) {
    std::string flag = args[i];
    if (flag.rfind("--", 0) != 0 && flag != "-h") {
      return make_error(ErrorCode::kInvalidArgument, "unexpected argument '" + flag + "' (flags start with --)");
    }
    if (is_switch(flag)) {
      if (flag == "--help" || flag == "-h") o.help = true;
      if (flag == "--no-noise") o.no_noise = true;
      if (flag == "--print-scenario") o.print_scenario = true;
      if (flag == "--quiet") o.quiet = true;
      continue;
    }
    std::string value;
    const size_t eq = flag.find('=');
    if (eq != std::string::npos) {
      value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
    } else {
      if (i + 1 >= args.size()) return flag_error(flag, "needs a value");
      value = args[++i];
    }
    SLICT_RETURN_IF_ERROR(apply_flag(o, flag, value));
  }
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
  return out;
}

Status run_cli(const CliOptions& cli, std::ostream& log) {
  SLICT_ASSIGN_OR_RETURN(ScenarioOptions scenario, resolve_scenario(cli));
  if (cli.print_scenario) {
    log << options_to_yaml(scenario);
    return ok_status();
  }
  SequenceOutput out = resolve_output(cli, scenario);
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

}  // namespace slict::sim
