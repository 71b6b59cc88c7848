#pragma once
// Writes a simulated sequence: a ROS 1 bag or an MCAP file with sensor_msgs/PointCloud2 per lidar
// sweep and sensor_msgs/Imu per sample, the body ground truth in TUM format at the IMU rate, the
// calibration (SensorOptions YAML) and the effective scenario YAML beside it.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/io/bag_formats.hpp"
#include "slict/msgs/cloud_decode.hpp"
#include "slict/sim/scenario.hpp"

namespace slict::sim {

enum class BagFormat { kRosbag1 = 0, kMcap = 1 };

struct SequenceOutput {
  std::string bag_path;
  BagFormat format = BagFormat::kRosbag1;
  io::Compression compression = io::Compression::kNone;
  std::string ground_truth_path;  // TUM; empty: not written
  std::string calibration_path;   // SensorOptions YAML; empty: not written
  std::string scenario_path;      // the effective ScenarioOptions YAML; empty: not written
  std::string imu_truth_path;     // CSV t,bgx,bgy,bgz,bax,bay,baz: the true IMU biases; empty: not written
  /// Record (receive) time = end of a sweep + lidar_delay, IMU stamp + imu_delay, in the true clock.
  Duration lidar_delay = Duration::milliseconds(2);
  Duration imu_delay = Duration::microseconds(500);
  /// Called after each sweep with (sweeps written, sweeps in total).
  std::function<void(size_t, size_t)> progress;
};

struct SequenceStats {
  size_t imu_samples = 0;
  std::vector<size_t> sweeps;      // per lidar
  std::vector<uint64_t> points;    // per lidar, all sweeps
  std::vector<uint64_t> beams;     // per lidar, all sweeps
  double simulate_seconds = 0.0;   // wall time casting rays and sampling the IMU
  double total_seconds = 0.0;      // wall time including encoding and writing
  uint64_t bag_bytes = 0;
};

/// The PointCloud2 layout lidar `options` writes (make_pointcloud2 of cloud_decode.hpp).
msgs::CloudLayout cloud_layout(const SimLidarOptions& options);

Result<SequenceStats> write_sequence(const Simulation& sim, const SequenceOutput& output);

/// Writes text to a file; errors name the path.
Status write_text_file(const std::string& path, const std::string& text);

}  // namespace slict::sim
