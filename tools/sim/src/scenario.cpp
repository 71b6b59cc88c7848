#include "slict/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace slict::sim {

void SimSensorsOptions::describe(FieldVisitor& v) {
  v.list("lidars", lidars, "one entry per lidar; the first is lidar 0");
  v.group("imu", imu, "the IMU (its frame is the body frame)");
}

Status SimSensorsOptions::validate() const {
  if (lidars.empty()) return make_error(ErrorCode::kInvalidArgument, "lidars: at least one lidar is needed");
  if (lidars.size() > 8) return make_error(ErrorCode::kInvalidArgument, "lidars: at most 8 lidars");
  for (size_t i = 0; i < lidars.size(); ++i) {
    if (lidars[i].topic == imu.topic) {
      return make_error(ErrorCode::kInvalidArgument, "lidars." + std::to_string(i) + ".topic: " + lidars[i].topic +
                                                         " is also the IMU topic");
    }
    for (size_t j = i + 1; j < lidars.size(); ++j) {
      if (lidars[i].topic == lidars[j].topic) {
        return make_error(ErrorCode::kInvalidArgument,
                          "lidars: lidars " + std::to_string(i) + " and " + std::to_string(j) + " share the topic " +
                              lidars[i].topic);
      }
    }
  }
  return ok_status();
}

void ScenarioOptions::describe(FieldVisitor& v) {
  v.field("name", name, "scenario name");
  v.field("seed", seed, Range::closed(0, 2147483647), "seed of the world layout, the motion's wiggles and the noise");
  v.field("world_seed", world_seed, Range::closed(-1, 2147483647),
          "seed of the world layout; -1: the seed (robots of one world share it)");
  v.field("duration", duration, Range::closed(0.5, 86400.0), "seconds of data");
  v.field("start_time_sec", start_time_sec, Range::closed(0, 2147483647), "Unix time of the sequence start, s");
  v.group("world", world, "the surfaces");
  v.group("trajectory", trajectory, "the body's motion");
  v.group("sensors", sensors, "lidars and IMU");
}

Status ScenarioOptions::validate() const {
  if (name.empty()) return make_error(ErrorCode::kInvalidArgument, "name: must not be empty");
  return ok_status();
}

const std::vector<std::string>& scenario_names() {
  static const std::vector<std::string> names = {"urban_loop", "forest", "corridor", "door_corridor", "aggressive"};
  return names;
}

SimLidarOptions vertical_lidar(const SimLidarOptions& first) {
  SimLidarOptions l = first;
  l.topic = "/lidar1/points";
  l.frame_id = "lidar1";
  // Rx(90 deg): the lidar's spin axis (its z) points along body -y; it sweeps the x-z plane.
  l.T_body_lidar = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * std::numbers::pi, Eigen::Vector3d::UnitX())),
                        Eigen::Vector3d(0.10, 0.0, 0.25));
  l.phase = Duration::nanoseconds(first.phase.ns() + first.sweep_period().ns() / 2);
  return l;
}

SimLidarOptions rosette_lidar(const SimLidarOptions& first) {
  SimLidarOptions l;  // the rosette defaults are a Livox Mid-40's
  l.topic = "/lidar1/points";
  l.frame_id = "lidar1";
  l.model = LidarModel::kRosette;
  l.layout = PointLayout::kLivox;
  // Ry(+10 deg) turns the boresight (lidar x) 10 deg below the body's x axis.
  l.T_body_lidar = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(10.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitY())),
                        Eigen::Vector3d(0.15, 0.0, 0.20));
  l.rate_hz = first.rate_hz;
  l.phase = Duration::nanoseconds(first.phase.ns() + first.sweep_period().ns() / 2);
  l.min_range = first.min_range;
  l.max_range = first.max_range;
  l.range_noise = first.range_noise;
  l.dropout = first.dropout;
  return l;
}

Result<ScenarioOptions> preset_scenario(const std::string& name) {
  ScenarioOptions s;
  s.name = name;
  if (name == "urban_loop") {
    s.world.kind = WorldKind::kUrban;
    s.trajectory.platform = Platform::kCar;
    s.trajectory.lane_offset = 2.0;
  } else if (name == "forest") {
    s.world.kind = WorldKind::kForest;
    s.trajectory.platform = Platform::kHandheld;
  } else if (name == "corridor") {
    s.world.kind = WorldKind::kCorridor;
    s.trajectory.platform = Platform::kHandheld;
  } else if (name == "door_corridor") {
    // The corridor with door frames every 7 m on alternating walls and a ceiling light per door: the jambs
    // observe the axis weakly (8 cm faces), the walls not at all.
    s.world.kind = WorldKind::kCorridor;
    s.world.corridor.door_spacing = 7.0;
    s.trajectory.platform = Platform::kHandheld;
  } else if (name == "aggressive") {
    s.world.kind = WorldKind::kUrban;
    s.world.urban.blocks_x = 1;
    s.world.urban.blocks_y = 1;
    s.trajectory.platform = Platform::kDrone;
    s.trajectory.lane_offset = 2.0;
    s.sensors.imu.rate_hz = 400.0;
  } else {
    std::string list;
    for (const auto& n : scenario_names()) list += (list.empty() ? "" : ", ") + n;
    return make_error(ErrorCode::kNotFound, "unknown scenario '" + name + "' (built in: " + list +
                                                "; or give a YAML file)");
  }
  return s;
}

Result<std::vector<ScenarioOptions>> fleet_scenarios(const ScenarioOptions& base, int robots, double spacing) {
  if (robots < 1 || robots > 8) {
    return make_error(ErrorCode::kInvalidArgument, "robots: 1 to 8, got " + std::to_string(robots));
  }
  if (!(spacing > 0.0) || spacing > 1000.0) {
    return make_error(ErrorCode::kInvalidArgument, "robot spacing: (0, 1000] m, got " + std::to_string(spacing));
  }
  std::vector<ScenarioOptions> out;
  for (int i = 0; i < robots; ++i) {
    ScenarioOptions s = base;
    s.name = base.name + "_robot" + std::to_string(i);
    s.world_seed = base.world_seed >= 0 ? base.world_seed : base.seed;
    if (i > 0) {
      if (base.seed > 2147483647 - i) return make_error(ErrorCode::kInvalidArgument, "seed: too large for a fleet");
      s.seed = base.seed + i;
      s.trajectory.start_offset = base.trajectory.start_offset - spacing * i;
    }
    out.push_back(std::move(s));
  }
  return out;
}

void make_noise_free(ScenarioOptions& scenario) {
  for (SimLidarOptions& l : scenario.sensors.lidars) {
    l.range_noise = 0.0;
    l.dropout = 0.0;
  }
  SimImuOptions& imu = scenario.sensors.imu;
  imu.gyro_noise = imu.accel_noise = 0.0;
  imu.gyro_bias_random_walk = imu.accel_bias_random_walk = 0.0;
  imu.initial_gyro_bias = imu.initial_accel_bias = 0.0;
}

SensorOptions calibration_of(const ScenarioOptions& scenario) {
  SensorOptions c;
  c.lidars.clear();
  for (const SimLidarOptions& l : scenario.sensors.lidars) c.lidars.push_back(l.calibration());
  c.imu = scenario.sensors.imu.calibration();
  c.primary_lidar = 0;
  c.stamp_source = StampSource::kHeader;
  return c;
}

Result<std::unique_ptr<Simulation>> Simulation::create(const ScenarioOptions& scenario) {
  SLICT_RETURN_IF_ERROR(scenario.validate());
  SLICT_RETURN_IF_ERROR(scenario.sensors.validate());
  for (const SimLidarOptions& l : scenario.sensors.lidars) SLICT_RETURN_IF_ERROR(l.validate());
  SLICT_RETURN_IF_ERROR(scenario.trajectory.validate());
  SLICT_RETURN_IF_ERROR(scenario.world.urban.validate());
  std::unique_ptr<Simulation> sim(new Simulation());
  sim->scenario_ = scenario;
  sim->start_ = Time::from_sec_nsec(scenario.start_time_sec, 0);
  double range = 0.0;
  for (const SimLidarOptions& l : scenario.sensors.lidars) range = std::max(range, l.max_range);
  const double reach = cruise_speed(scenario.trajectory) * scenario.duration.seconds();
  SLICT_ASSIGN_OR_RETURN(sim->scene_, make_scene(scenario.world, reach, range, sim->world_seed()));
  SLICT_ASSIGN_OR_RETURN(sim->trajectory_, make_trajectory(scenario.trajectory, sim->scene_->route, sim->start_,
                                                           scenario.duration, sim->seed()));
  return sim;
}

uint64_t Simulation::world_seed() const {
  return static_cast<uint64_t>(scenario_.world_seed >= 0 ? scenario_.world_seed : scenario_.seed);
}

int64_t Simulation::sweep_count(size_t lidar) const {
  const SimLidarOptions& l = scenario_.sensors.lidars[lidar];
  const int64_t span = scenario_.duration.ns() - l.phase.ns() - l.sweep_period().ns();
  return span < 0 ? 0 : span / l.sweep_period().ns() + 1;
}

SimSweep Simulation::sweep(size_t lidar, int64_t index) const {
  return simulate_sweep(scene_->world, trajectory_, scenario_.sensors.lidars[lidar], static_cast<uint8_t>(lidar),
                        start_, index, seed());
}

size_t Simulation::imu_count() const {
  return static_cast<size_t>(std::floor(scenario_.duration.seconds() * scenario_.sensors.imu.rate_hz)) + 1;
}

std::vector<ImuRecord> Simulation::imu() const {
  return simulate_imu(trajectory_, scenario_.sensors.imu, start_, imu_count(), seed());
}

std::vector<StampedPose> Simulation::ground_truth(const std::vector<ImuRecord>& imu) const {
  std::vector<StampedPose> gt;
  gt.reserve(imu.size());
  for (const ImuRecord& r : imu) gt.push_back({r.t_true, trajectory_.pose(r.t_true)});
  return gt;
}

}  // namespace slict::sim
