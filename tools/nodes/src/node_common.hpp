#pragma once
// What slict_odometry, slict_map_server, slict_loop_server and slict_container share: the common command
// line (--config FILE [--set key=value] [--domain N] [--dds-config FILE] [--security DIR [--identity NAME]]
// [--out DIR]), the configuration,
// the participant, clean stops on SIGINT/SIGTERM, and the files each component writes with --out (in
// slict_offline's names).
#include <memory>
#include <string>
#include <vector>

#include "slict/app/system_options.hpp"
#include "slict/cli/cli.hpp"
#include "slict/dds/executor.hpp"
#include "slict/dds/participant.hpp"
#include "slict/loop/loop_component.hpp"
#include "slict/mapping/map_server_component.hpp"
#include "slict/odometry/odometry_component.hpp"

namespace slict::nodes {

struct NodeArgs {
  std::string config;
  std::vector<OptionOverride> overrides;
  uint32_t domain = 0;
  std::string dds_config;
  dds::SecurityOptions security;  // identity empty: the process's role (default_identity)
  std::string out;
  uint32_t robot_id = 0;
  std::vector<uint32_t> robots{0};
  std::string sensor_qos = "sensor_data";
  std::string sensor_namespace;  // prefixed to the configured sensor topics (odometry)
  bool compress_keyframes = false;
  double snapshot_period = 5.0;
  std::string query_dump_dir;  // map server test hook (MapServerOptions::query_dump_dir)
  std::string store;           // map and loop server: the keyframe store (map server default: <out>/keyframes.db)
};

/// Adds the common options (and --help, --version: slict/cli/cli.hpp) to `app`; `robot` adds --robot-id (odometry), `robots` --robots (servers).
void add_common_options(CLI::App& app, NodeArgs& args, bool robot, bool robots);
/// Blocks SIGINT and SIGTERM in this thread and every thread started after it (call first in main).
void block_stop_signals();
/// Waits for SIGINT or SIGTERM (blocked by block_stop_signals); returns the signal's name.
std::string wait_for_stop_signal();
/// Lets glibc keep freed multi-MB buffers (clouds, keyframes) for reuse instead of returning them to the kernel
/// on every free (run_components does it for every component executable).
void keep_freed_memory();

Result<app::SystemOptions> load_system_options(const NodeArgs& args);
/// The identity a process takes from a slict_security folder without --identity: odometry_robot<R> for
/// slict_odometry --robot-id R, map_server, loop_server, and the program's name for others (slict_container).
std::string default_identity(const std::string& program, uint32_t robot_id);
Result<std::shared_ptr<dds::Participant>> make_participant(const NodeArgs& args, const std::string& name);

/// The anchor robot of the servers: fleet.anchor_robot, or the first of --robots when that is -1. An anchor
/// that is not among --robots is an error naming the key.
Result<uint32_t> anchor_robot(const app::SystemOptions& o, const NodeArgs& args);
Result<odometry::OdometryComponentOptions> odometry_options(const app::SystemOptions& o, const NodeArgs& args);
Result<mapping::MapServerOptions> map_server_options(const app::SystemOptions& o, const NodeArgs& args);
Result<loop::LoopComponentOptions> loop_options(const app::SystemOptions& o, const NodeArgs& args);

/// --out files: the odometry's odometry.tum (every scan's latest estimate, written as it is published:
/// OdometryComponentOptions::trajectory_path); the map server's keyframes.tum
/// (final corrected keyframe poses of robot 0; keyframes_robot<r>.tum for others), map_surfels.ply and map.vdb
/// (the keyframe store is written while running; the export_map service writes the points and the native map);
/// the loop server's pose_graph.tum per robot and loop_report.json.
Status write_map_server_outputs(const mapping::MapServerComponent& c, const std::vector<uint32_t>& robots,
                                const std::string& dir);
Status write_loop_outputs(const loop::LoopComponent& c, const std::string& dir);

}  // namespace slict::nodes

namespace slict::nodes {

/// Which components a process runs.
struct ComponentChoice {
  bool odometry = false, map_server = false, loop_server = false;
};
/// Parses "odometry,map_server,loop_server" (any non-empty subset).
Result<ComponentChoice> parse_components(const std::string& list);

/// Builds the chosen components on one participant (each with its own executor thread), runs them until
/// SIGINT/SIGTERM, stops them (the odometry finishes its buffered scans and publishes its last keyframes),
/// writes --out, and prints one summary line per component. Returns the exit code.
int run_components(const std::string& program, const NodeArgs& args, const ComponentChoice& choice);

}  // namespace slict::nodes
