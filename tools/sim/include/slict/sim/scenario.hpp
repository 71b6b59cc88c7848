#pragma once
// A scenario: world, trajectory, sensors and noise, in one typed options struct (YAML-loadable, the
// files in config/sim/ are instances), and the Simulation built from it.
#include <memory>
#include <string>
#include <vector>

#include "slict/interfaces/options.hpp"
#include "slict/interfaces/sensors.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/sim/imu.hpp"
#include "slict/sim/lidar.hpp"
#include "slict/sim/motion.hpp"
#include "slict/sim/worlds.hpp"

namespace slict::sim {

struct SimSensorsOptions final : Options {
  std::vector<SimLidarOptions> lidars = std::vector<SimLidarOptions>(1);
  SimImuOptions imu;

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

struct ScenarioOptions final : Options {
  std::string name = "custom";
  int seed = 1;
  int world_seed = -1;               // seed of the world layout; -1: `seed` (robots of a fleet share it)
  Duration duration = Duration::seconds(60.0);
  int start_time_sec = 1700000000;   // Unix time of the sequence start (s)
  WorldOptions world;
  TrajectoryOptions trajectory;
  SimSensorsOptions sensors;

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

/// Names of the built-in scenarios: urban_loop, forest, corridor, door_corridor, aggressive.
const std::vector<std::string>& scenario_names();
/// A built-in scenario by name; an error lists the names.
Result<ScenarioOptions> preset_scenario(const std::string& name);
/// The second lidar `--lidars 2` adds: a spinning lidar turned on its side (spin axis along body y),
/// like the vertical Ouster of NTU VIRAL, with its sweeps half a period after lidar 0's.
SimLidarOptions vertical_lidar(const SimLidarOptions& first);
/// The second lidar `--second-lidar rosette` adds: a Livox Mid-40-like solid-state lidar (38.4 deg
/// circular field of view, 100k points/s, offset_time layout) looking forward and 10 deg down, at
/// lidar 0's rate with its frames half a period after lidar 0's sweeps.
SimLidarOptions rosette_lidar(const SimLidarOptions& first);
/// The scenarios of `robots` robots in the world of `base`: robot 0 is `base`; robot i > 0 has the seed
/// base.seed + i (its own motion wiggles and noise), the world seed of robot 0 (one world for all) and starts
/// i * `spacing` m back along the route from robot 0's start (same loop, same direction), so it drives
/// where robot 0 has mapped. Named <base.name>_robot<i>.
Result<std::vector<ScenarioOptions>> fleet_scenarios(const ScenarioOptions& base, int robots, double spacing);
/// Removes every noise source (range noise, dropouts, IMU noise and biases).
void make_noise_free(ScenarioOptions& scenario);

/// The calibration of the scenario's sensors, in the format the odometry's configuration includes.
SensorOptions calibration_of(const ScenarioOptions& scenario);

/// A scenario made ready to sample: world, trajectory, sensor timing.
class Simulation {
 public:
  static Result<std::unique_ptr<Simulation>> create(const ScenarioOptions& scenario);

  const ScenarioOptions& scenario() const { return scenario_; }
  const World& world() const { return scene_->world; }
  const Trajectory& trajectory() const { return trajectory_; }
  uint64_t seed() const { return static_cast<uint64_t>(scenario_.seed); }
  /// The seed of the world layout: world_seed, or seed when that is -1.
  uint64_t world_seed() const;
  Time start() const { return start_; }
  Time end() const { return start_ + scenario_.duration; }

  /// Sweeps of lidar `id` that start and end inside [start, end].
  int64_t sweep_count(size_t lidar) const;
  SimSweep sweep(size_t lidar, int64_t index) const;
  size_t imu_count() const;
  std::vector<ImuRecord> imu() const;
  /// The body pose at every IMU sample (true clock).
  std::vector<StampedPose> ground_truth(const std::vector<ImuRecord>& imu) const;

 private:
  Simulation() = default;

  ScenarioOptions scenario_;
  std::unique_ptr<Scene> scene_;
  Trajectory trajectory_;
  Time start_;
};

}  // namespace slict::sim
