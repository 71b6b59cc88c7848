#pragma once
// The command line of slict_sim: flags, the scenario they select and adjust, and the run.
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "slict/cli/cli.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/sim/scenario.hpp"
#include "slict/sim/sequence.hpp"

namespace slict::sim {

/// Which lidar 1 `--lidars 2` adds: vertical_lidar() or rosette_lidar() (scenario.hpp).
enum class SecondLidar { kVertical = 0, kRosette = 1 };

struct CliOptions {
  std::string scenario = "urban_loop";  // a built-in name or a YAML file
  std::optional<int> seed;
  std::optional<double> duration;       // s
  std::optional<double> imu_rate;       // Hz
  std::optional<int> lidar_rings;
  std::optional<int> lidars;            // 1 or 2
  std::optional<SecondLidar> second_lidar;  // the lidar 1 that --lidars 2 adds (implies --lidars 2)
  std::optional<LidarModel> lidar_model;
  std::optional<PointLayout> layout;
  std::optional<BagFormat> format;      // default: from the --out extension (.mcap), else bag
  io::Compression compression = io::Compression::kNone;
  std::string out;                      // default: <scenario name>.bag / .mcap
  std::string gt;                       // default: <out stem>.gt.tum
  std::string calib;                    // default: <out stem>.calib.yaml
  std::string imu_truth;                // the true IMU biases (CSV); default: not written
  std::vector<OptionOverride> overrides;  // --set key=value into the scenario
  int robots = 1;                       // > 1: one sequence per robot in the folder --out (fleet_scenarios)
  double robot_spacing = 15.0;          // m along the route between consecutive robots' starts
  bool no_noise = false;
  bool print_scenario = false;
  bool quiet = false;
  int threads = 0;                      // 0: all cores
};

/// Adds slict_sim's flags to `app` (the tools' CLI11 style, slict/cli/cli.hpp), filling `o` when it parses.
void add_cli_options(CLI::App& app, CliOptions& o);
/// Parses argv[1..] with those flags; errors name the flag and the value at fault.
Result<CliOptions> parse_cli(const std::vector<std::string>& args);

/// The scenario the flags select (preset or file), with lidar 1 added or removed by --lidars and
/// --second-lidar, then --set applied (so sensors.lidars.1.* reaches an added lidar), then the other flags.
Result<ScenarioOptions> resolve_scenario(const CliOptions& cli);
/// Output paths from the flags and the scenario name.
SequenceOutput resolve_output(const CliOptions& cli, const ScenarioOptions& scenario);

/// With --robots N > 1: robot i's files in the folder `cli.out`, DIR/robot<i>/sequence.{bag|mcap,gt.tum,
/// calib.yaml,scenario.yaml}.
SequenceOutput robot_output(const CliOptions& cli, size_t robot);

/// Builds and writes the sequence (or one per robot), printing a summary to `log` (unless quiet).
Status run_cli(const CliOptions& cli, std::ostream& log);

}  // namespace slict::sim
