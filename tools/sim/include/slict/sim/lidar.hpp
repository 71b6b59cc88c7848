#pragma once
// Lidar models: a spinning N-ring lidar (columns fired in turn across the sweep, every ring of a
// column at once) and a Livox-like solid-state lidar whose two counter-rotating prisms trace a
// non-repetitive rosette. Every return is cast from the sensor pose at its own instant.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/options.hpp"
#include "slict/interfaces/sensors.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/sim/trajectory.hpp"
#include "slict/sim/world.hpp"

namespace slict::sim {

enum class LidarModel { kSpinning = 0, kRosette = 1 };
/// The PointCloud2 field layout, as the drivers write it (msgs::CloudTimeConvention).
enum class PointLayout { kOuster = 0, kVelodyne = 1, kLivox = 2, kHesai = 3, kNoTime = 4 };

struct SimLidarOptions final : Options {
  std::string topic = "/lidar0/points";
  std::string frame_id = "lidar0";
  LidarModel model = LidarModel::kSpinning;
  Pose T_body_lidar = Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.05, 0.0, 0.12));
  Duration time_offset;              // t_body = t_lidar_stamp + time_offset (the lidar clock runs behind)
  double rate_hz = 10.0;             // sweeps (frames) per second
  Duration phase;                    // start of the first sweep after the sequence start
  // Spinning.
  int rings = 16;
  int columns = 1024;                // firings per revolution
  double vertical_fov_min_deg = -16.6;
  double vertical_fov_max_deg = 16.6;
  SpinDirection spin_direction = SpinDirection::kCounterClockwise;
  // Rosette (boresight along the lidar x axis).
  double rosette_fov_deg = 38.4;     // diameter of the circular field of view
  double point_rate = 100000.0;      // returns per second (all lines)
  int lines = 1;                     // lasers, each the same rosette turned by 2 pi / lines
  double prism_hz_a = 121.57;        // rotation rates of the two prisms, incommensurate
  double prism_hz_b = 77.73;
  // Returns.
  double min_range = 0.5;            // m
  double max_range = 100.0;          // m
  double range_noise = 0.02;         // m, standard deviation along the beam
  double dropout = 0.01;             // probability that a return is lost
  PointLayout layout = PointLayout::kOuster;
  StampPosition stamp_position = StampPosition::kStart;  // end with ouster/livox: see times_from_sweep_start()

  void describe(FieldVisitor& v) override;
  Status validate() const override;

  Duration sweep_period() const;
  /// End-stamped clouds with an unsigned time field (ouster, livox) count their times from the sweep
  /// start, as NTU VIRAL's Ouster driver does (time_reference sweep_start); the others from the header.
  bool times_from_sweep_start() const;
  /// Beams per sweep: rings x columns, or point_rate / rate_hz.
  size_t beams_per_sweep() const;
  /// What the odometry's configuration needs to read this lidar's clouds (sensors.hpp).
  LidarOptions calibration() const;
};

/// One beam of a sweep: when (from the sweep start) and where it points in the lidar frame.
struct Beam {
  int64_t dt_ns = 0;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // unit, lidar frame
  uint16_t ring = 0;
};

/// The beams of sweep `index` in firing order. Spinning: column-major, rings from the lowest
/// elevation (ring 0) up. Rosette: continues the pattern across sweeps (non-repetitive).
std::vector<Beam> sweep_beams(const SimLidarOptions& options, int64_t index);

/// One simulated sweep. `cloud` is in the lidar frame; cloud.stamp is the sweep start in the lidar's
/// clock (true time - time_offset) and each dt_ns is from it.
struct SimSweep {
  int64_t index = 0;
  Time start_true;      // sweep start in the body (true) clock
  PointCloud cloud;
  size_t beams = 0;
  size_t no_return = 0;   // nothing within max range (sky, far away)
  size_t out_of_range = 0;  // closer than min_range or beyond max_range after noise
  size_t dropped = 0;     // random dropouts
};

/// Start of sweep `index` in the true clock, for a sequence starting at `sequence_start`.
Time sweep_start(const SimLidarOptions& options, Time sequence_start, int64_t index);

/// Casts every beam of sweep `index` of lidar `lidar_id` from the lidar pose at the beam's own time.
/// Deterministic for (seed, lidar_id, index) whatever the thread count. The world must be built.
SimSweep simulate_sweep(const World& world, const Trajectory& trajectory, const SimLidarOptions& options,
                        uint8_t lidar_id, Time sequence_start, int64_t index, uint64_t seed);

}  // namespace slict::sim
