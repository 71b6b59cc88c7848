#include "node_common.hpp"

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "slict/cli/json.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/interfaces/trajectory_io.hpp"
#include "slict/mapping/map_export.hpp"

namespace slict::nodes {

namespace fs = std::filesystem;

void add_common_options(CLI::App& app, NodeArgs& a, bool robot, bool robots) {
  cli::configure(app);
  app.add_option("--config", a.config, "slict configuration (YAML; config/README.md lists every key)")->required();
  cli::add_set(app, a.overrides, "override one key: --set odometry.max_iterations=8 (repeatable)");
  app.add_option("--domain", a.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--dds-config", a.dds_config,
                 "Cyclone DDS XML (default: the built-in loopback configuration, as config/dds/loopback.xml)")
      ->check(CLI::ExistingFile);
  app.add_option("--security", a.security.dir, "DDS Security folder made by slict_security init (default: no security)");
  app.add_option("--identity", a.security.identity, "identity in the --security folder (default: the process's role)");
  app.add_option("--out", a.out, "write what this process holds into DIR when it stops");
  if (robot) app.add_option("--robot-id", a.robot_id, "robot id of this odometry's keyframes");
  if (robots) app.add_option("--robots", a.robots, "robot ids to serve (others are counted and ignored)")->delimiter(',');
}

void block_stop_signals() {
  // A process started in the background by a shell without job control inherits SIGINT ignored, and an
  // ignored signal is discarded even when blocked and waited for: take them back to the default first.
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

std::string wait_for_stop_signal() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  int sig = 0;
  sigwait(&set, &sig);
  return sig == SIGINT ? "SIGINT" : "SIGTERM";
}

Result<app::SystemOptions> load_system_options(const NodeArgs& args) {
  app::SystemOptions options;
  SLICT_RETURN_IF_ERROR(load_options_from_file(args.config, options, args.overrides));
  return options;
}

std::string default_identity(const std::string& program, uint32_t robot_id) {
  if (program == "slict_odometry") return "odometry_robot" + std::to_string(robot_id);
  if (program == "slict_map_server") return "map_server";
  if (program == "slict_loop_server") return "loop_server";
  return program;
}

Result<std::shared_ptr<dds::Participant>> make_participant(const NodeArgs& args, const std::string& name) {
  dds::ParticipantOptions p;
  p.domain = args.domain;
  p.config_file = args.dds_config;
  p.name = name;
  p.security = args.security;
  if (p.security.enabled() && p.security.identity.empty()) p.security.identity = default_identity(name, args.robot_id);
  return dds::Participant::create(p);
}

Result<odometry::OdometryComponentOptions> odometry_options(const app::SystemOptions& o, const NodeArgs& args) {
  odometry::OdometryComponentOptions c;
  c.sensors = o.sensors;
  for (auto& lidar : c.sensors.lidars) lidar.topic = args.sensor_namespace + lidar.topic;
  c.sensors.imu.topic = args.sensor_namespace + c.sensors.imu.topic;
  if (!args.sensor_namespace.empty()) {  // /robot1: frames robot1/odom and robot1/body, as a ROS tf prefix
    c.odom_frame = args.sensor_namespace.substr(1) + "/" + c.odom_frame;
    c.body_frame = args.sensor_namespace.substr(1) + "/" + c.body_frame;
  }
  c.sync = o.frontend.sync_options(o.sensors, false);
  c.estimator = o.odometry;
  c.map = o.map;
  c.imu_noise = app::imu_noise(o.sensors.imu);
  c.gravity = o.sensors.imu.gravity;
  c.correction.shift = o.loop.apply.window_yaw_only ? odometry::WindowShift::kYawTranslation
                                                    : odometry::WindowShift::kFull;
  c.correction.min_translation = o.loop.apply.min_translation;
  c.correction.min_rotation_deg = o.loop.apply.min_rotation_deg;
  c.robot_id = args.robot_id;
  if (args.sensor_qos == "sensor_data") {
    c.sensor_qos = dds::QosProfile::kSensorData;
  } else if (args.sensor_qos == "playback") {
    c.sensor_qos = dds::QosProfile::kPlayback;
  } else {
    return make_error(ErrorCode::kInvalidArgument,
                      "--sensor-qos " + args.sensor_qos + ": expected sensor_data (live drivers) or playback (slict_play)");
  }
  c.delivery = o.delivery;
  c.keyframe_encoding =
      args.compress_keyframes ? dds::KeyframeCloudEncoding::kQuantizedZstd : dds::KeyframeCloudEncoding::kPlain;
  return c;
}

Result<uint32_t> anchor_robot(const app::SystemOptions& o, const NodeArgs& args) {
  if (o.fleet.anchor_robot < 0) return args.robots.empty() ? 0U : args.robots.front();
  const auto anchor = static_cast<uint32_t>(o.fleet.anchor_robot);
  if (!args.robots.empty() && std::find(args.robots.begin(), args.robots.end(), anchor) == args.robots.end()) {
    return make_error(ErrorCode::kInvalidArgument, "fleet.anchor_robot: robot " + std::to_string(anchor) +
                                                       " is not among the robots served (--robots)");
  }
  return anchor;
}

Result<mapping::MapServerOptions> map_server_options(const app::SystemOptions& o, const NodeArgs& args) {
  mapping::MapServerOptions m;
  SLICT_ASSIGN_OR_RETURN(m.anchor_robot, anchor_robot(o, args));
  m.map = o.map;
  m.robots = args.robots;
  m.snapshot_period = Duration::seconds(args.snapshot_period);
  m.store_path = args.store;
  if (m.store_path.empty() && !args.out.empty()) m.store_path = (fs::path(args.out) / "keyframes.db").string();
  m.store_sync = o.delivery.store_sync;
  m.cached_clouds = static_cast<size_t>(o.delivery.cached_clouds);
  m.min_translation = o.loop.apply.min_translation;
  m.min_rotation_deg = o.loop.apply.min_rotation_deg;
  m.query_dump_dir = args.query_dump_dir;
  return m;
}

Result<loop::LoopComponentOptions> loop_options(const app::SystemOptions& o, const NodeArgs& args) {
  loop::LoopComponentOptions l;
  SLICT_ASSIGN_OR_RETURN(l.anchor_robot, anchor_robot(o, args));
  l.loop = o.loop;
  l.robots = args.robots;
  l.store_path = args.store;
  l.store_sync = o.delivery.store_sync;
  l.gap_wait = o.delivery.gap_wait;
  l.cached_clouds = static_cast<size_t>(o.delivery.cached_clouds);
  return l;
}

namespace {

Status make_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return make_error(ErrorCode::kIo, "cannot create output folder '" + dir + "': " + ec.message());
  return ok_status();
}

std::vector<StampedPose> keyframe_poses(const std::vector<Keyframe>& keyframes) {
  std::vector<StampedPose> out;
  for (const Keyframe& k : keyframes) out.push_back(StampedPose{k.stamp, k.T_world_body});
  return out;
}

}  // namespace

Status write_map_server_outputs(const mapping::MapServerComponent& c, const std::vector<uint32_t>& robots,
                                const std::string& dir) {
  SLICT_RETURN_IF_ERROR(make_dir(dir));
  for (uint32_t r : robots) {
    const std::string name = r == 0 ? "keyframes.tum" : "keyframes_robot" + std::to_string(r) + ".tum";
    SLICT_RETURN_IF_ERROR(write_trajectory((fs::path(dir) / name).string(), keyframe_poses(c.keyframes(r)),
                                               TrajectoryFormat::kTum));
  }
  // The stop writes what is small (surfels, OpenVDB); the points and the native map file hold every keyframe's
  // cloud again (hundreds of MB after minutes), which the keyframe store already has on disk: slict_remap, or
  // the export_map service with "ply_points,native", writes them.
  mapping::MapExportSet set;
  set.points = false;
  set.native = false;
  SLICT_ASSIGN_OR_RETURN(auto written, mapping::write_map_exports(c.map(), dir, set));
  (void)written;
  return ok_status();
}

Status write_loop_outputs(const loop::LoopComponent& c, const std::string& dir) {
  SLICT_RETURN_IF_ERROR(make_dir(dir));
  cli::Json report;
  const loop::LoopComponentStats s = c.stats();
  report["keyframes"] = s.keyframes;
  report["searched"] = s.searched;
  report["loops"] = s.loops;
  report["corrections"] = s.corrections;
  report["bad_keyframes"] = s.bad_keyframes;
  report["duplicate_keyframes"] = s.duplicate_keyframes;
  report["other_robots"] = s.other_robots;
  report["search_s"] = s.search_s;
  report["last_error"] = s.last_error;
  cli::Json robots = cli::Json::array();
  const loop::FleetCorrector& fleet = c.fleet();
  const loop::LoopCloser& closer = fleet.closer();
  for (const loop::FleetRobotStatus& r : fleet.robots()) {
    std::vector<StampedPose> poses;
    for (const auto& e : closer.database().entries()) {
      if (e.robot == r.robot) poses.push_back(StampedPose{e.stamp, e.T_world_body});
    }
    const std::string name = r.robot == 0 ? "pose_graph.tum" : "pose_graph_robot" + std::to_string(r.robot) + ".tum";
    SLICT_RETURN_IF_ERROR(write_trajectory((fs::path(dir) / name).string(), poses, TrajectoryFormat::kTum));
    cli::Json robot = {{"robot", r.robot},
                       {"state", r.state == loop::RobotState::kLocalised ? "localised" : "waiting for relocalisation"},
                       {"keyframes", poses.size()},
                       {"held", r.held},
                       {"relocalization_attempts", r.attempts},
                       {"reason", r.reason},
                       {"pose_graph", name}};
    cli::Json cov = cli::Json::array();
    for (int i = 0; i < 6; ++i) cov.push_back(std::sqrt(std::max(0.0, r.covariance(i, i))));
    robot["relocalization_sigma"] = cov;  // [phi; rho]: rad, m
    robots.push_back(robot);
  }
  report["loops_accepted"] = closer.loops_accepted();
  report["inter_robot_loops"] = closer.inter_robot_loops();
  report["anchor_robot"] = fleet.anchor();
  // Every accepted loop and relocalisation edge, with the keyframes' stamps, so a run can be checked against
  // ground truth.
  cli::Json edges = cli::Json::array();
  for (const loop::FleetEdge& e : fleet.edges()) {
    auto stamp_of = [&](uint32_t robot, uint64_t id) -> int64_t {
      const auto i = closer.database().index_of(loop::fleet_key(robot, id));
      return i ? closer.database().at(*i).stamp.ns() : -1;
    };
    const Pose& T = e.T_from_to;
    edges.push_back({{"kind", e.relocalization ? "relocalization" : "loop"},
                     {"from_robot", e.from_robot},
                     {"from_id", e.from_id},
                     {"from_stamp_ns", stamp_of(e.from_robot, e.from_id)},
                     {"to_robot", e.to_robot},
                     {"to_id", e.to_id},
                     {"to_stamp_ns", stamp_of(e.to_robot, e.to_id)},
                     {"T_from_to", {T.p.x(), T.p.y(), T.p.z(), T.q.x(), T.q.y(), T.q.z(), T.q.w()}}});
  }
  report["loop_edges"] = edges;
  report["robots"] = robots;
  std::ofstream out(fs::path(dir) / "loop_report.json");
  out << cli::json_text(report, 2) << "\n";
  if (!out) return make_error(ErrorCode::kIo, "cannot write " + (fs::path(dir) / "loop_report.json").string());
  return ok_status();
}

}  // namespace slict::nodes

namespace slict::nodes {

Result<ComponentChoice> parse_components(const std::string& list) {
  ComponentChoice c;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    if (name == "odometry") {
      c.odometry = true;
    } else if (name == "map_server") {
      c.map_server = true;
    } else if (name == "loop_server") {
      c.loop_server = true;
    } else {
      return make_error(ErrorCode::kInvalidArgument,
                        "unknown component '" + name + "' (known: odometry, map_server, loop_server)");
    }
    start = comma + 1;
  }
  return c;
}

namespace {

int fail(const std::string& program, const std::string& message) { return cli::fail(program, message); }

}  // namespace

void keep_freed_memory() {
  // Clouds and keyframes are multi-MB buffers made and freed at 10 Hz. glibc serves such sizes with mmap
  // and gives them back to the kernel on free, so every message would page-fault its buffers in afresh
  // (about as long as decoding them, BENCHMARK.md "Keyframe delivery"). Serve them from the heap and keep
  // up to 256 MB of freed memory for reuse instead.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

int run_components(const std::string& program, const NodeArgs& args, const ComponentChoice& choice) {
  keep_freed_memory();
  auto options = load_system_options(args);
  if (!options.ok()) return fail(program, options.error().message);
  if (choice.map_server || choice.loop_server) {  // before any DDS traffic
    const auto anchor = anchor_robot(*options, args);
    if (!anchor.ok()) return fail(program, anchor.error().message);
  }
  auto participant = make_participant(args, program);
  if (!participant.ok()) return fail(program, participant.error().message);
  if (!args.out.empty()) {  // the map server's store is in it from the start
    const Status s = make_dir(args.out);
    if (!s.ok()) return fail(program, s.error().message);
  }
  std::vector<std::unique_ptr<dds::Executor>> executors;
  auto executor = [&]() -> Result<dds::Executor*> {
    SLICT_ASSIGN_OR_RETURN(auto e, dds::Executor::create(*participant));
    executors.push_back(std::move(e));
    return executors.back().get();
  };
  std::unique_ptr<odometry::OdometryComponent> odom;
  std::unique_ptr<mapping::MapServerComponent> map;
  std::unique_ptr<loop::LoopComponent> loop;
  Status built = [&]() -> Status {
    if (choice.map_server) {
      SLICT_ASSIGN_OR_RETURN(auto* e, executor());
      SLICT_ASSIGN_OR_RETURN(auto map_options, map_server_options(*options, args));
      SLICT_ASSIGN_OR_RETURN(map, mapping::MapServerComponent::create(*participant, *e, std::move(map_options)));
    }
    if (choice.loop_server) {
      SLICT_ASSIGN_OR_RETURN(auto* e, executor());
      SLICT_ASSIGN_OR_RETURN(auto loop_component_options, loop_options(*options, args));
      SLICT_ASSIGN_OR_RETURN(loop, loop::LoopComponent::create(*participant, *e, std::move(loop_component_options)));
    }
    if (choice.odometry) {
      SLICT_ASSIGN_OR_RETURN(auto* e, executor());
      SLICT_ASSIGN_OR_RETURN(auto o, odometry_options(*options, args));
      if (!args.out.empty()) o.trajectory_path = (fs::path(args.out) / "odometry.tum").string();  // as it goes
      o.on_sensor_publishers = [program](const std::string& topic, uint32_t publishers) {
        std::printf("%s: %s has %u publisher%s\n", program.c_str(), topic.c_str(), publishers,
                    publishers == 1 ? "" : "s");
        std::fflush(stdout);
      };
      SLICT_ASSIGN_OR_RETURN(odom, odometry::OdometryComponent::create(*participant, *e, std::move(o)));
    }
    for (auto& e : executors) SLICT_RETURN_IF_ERROR(e->start());
    return ok_status();
  }();
  if (!built.ok()) return fail(program, built.error().message);
  const dds::SecurityOptions& security = (*participant)->options().security;
  std::printf("%s: running on DDS domain %u (%s%s%s); stop with SIGINT or SIGTERM\n", program.c_str(), args.domain,
              args.dds_config.empty() ? "loopback" : args.dds_config.c_str(),
              security.enabled() ? ", secured as " : ", unsecured", security.identity.c_str());
  std::fflush(stdout);
  const std::string signal = wait_for_stop_signal();
  for (auto& e : executors) e->stop();
  int rc = 0;
  if (odom) {
    // With acknowledgements the stop waits (bounded) for the map server to acknowledge the last keyframes.
    const Status s = odom->finish(options->delivery.keep_until_acknowledged ? Duration::seconds(10)
                                                                            : Duration::milliseconds(1000));
    if (!s.ok()) rc = fail(program, s.error().message);
  }
  // After the odometry's: in a container its last keyframes are in the readers by now. The loop server's
  // first, so that a container's map server also takes the corrections of those last keyframes.
  if (loop) loop->finish();
  if (map) map->finish();
  if (!args.out.empty()) {
    Status s = ok_status();
    if (const auto st = odom ? odom->stats() : odometry::OdometryComponentStats{}; st.trajectory_errors > 0) {
      s = make_error(ErrorCode::kIo, std::to_string(st.trajectory_errors) + " states not written; the first: " +
                                         st.trajectory_error);
    }
    if (map && s.ok()) s = write_map_server_outputs(*map, args.robots, args.out);
    if (loop && s.ok()) s = write_loop_outputs(*loop, args.out);
    if (!s.ok()) rc = fail(program, "writing " + args.out + ": " + s.error().message);
  }
  std::printf("%s: stopped by %s\n", program.c_str(), signal.c_str());
  if (odom) std::printf("%s\n", odom->summary().c_str());
  if (map) std::printf("%s\n", map->summary().c_str());
  if (loop) std::printf("%s\n", loop->summary().c_str());
  std::fflush(stdout);
  return rc;
}

}  // namespace slict::nodes
