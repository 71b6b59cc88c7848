#include "slict/sim/sequence.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "slict/interfaces/options_yaml.hpp"
#include "slict/interfaces/trajectory_io.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::sim {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Topics {
  std::vector<int> lidars;
  int imu = -1;
};

io::Encoding encoding_of(BagFormat f) { return f == BagFormat::kRosbag1 ? io::Encoding::kRos1 : io::Encoding::kCdr; }

Result<std::unique_ptr<io::BagWriter>> open_writer(const SequenceOutput& out) {
  if (out.format == BagFormat::kRosbag1) return io::create_rosbag1(out.bag_path, out.compression);
  return io::create_mcap(out.bag_path, out.compression);
}

Result<Topics> add_topics(io::BagWriter& w, const ScenarioOptions& s, BagFormat f) {
  const bool ros1 = f == BagFormat::kRosbag1;
  Topics t;
  for (const SimLidarOptions& l : s.sensors.lidars) {
    SLICT_ASSIGN_OR_RETURN(const int id, w.add_topic(l.topic, ros1 ? msgs::kPointCloud2Ros1 : msgs::kPointCloud2Ros2,
                                                     ros1 ? io::pointcloud2_definition_ros1()
                                                          : io::pointcloud2_definition_ros2()));
    t.lidars.push_back(id);
  }
  SLICT_ASSIGN_OR_RETURN(t.imu, w.add_topic(s.sensors.imu.topic, ros1 ? msgs::kImuRos1 : msgs::kImuRos2,
                                            ros1 ? io::imu_definition_ros1() : io::imu_definition_ros2()));
  return t;
}

/// The Imu message of one sample, with the white-noise variances of the discrete samples on the diagonals.
msgs::ImuMsg imu_message(const ImuRecord& r, const SimImuOptions& o, uint32_t seq) {
  msgs::ImuMsg msg = msgs::make_imu_msg(r.measured, o.frame_id);
  msg.header.seq = seq;
  const double var_gyro = o.gyro_noise * o.gyro_noise * o.rate_hz;
  const double var_accel = o.accel_noise * o.accel_noise * o.rate_hz;
  for (int i = 0; i < 3; ++i) {
    msg.angular_velocity_covariance[4 * i] = var_gyro;
    msg.linear_acceleration_covariance[4 * i] = var_accel;
  }
  return msg;
}

/// The next sweep to write: the lidar whose next sweep ends first.
struct SweepCursor {
  size_t lidar = 0;
  int64_t index = 0;
  Time log_time;
};

std::vector<SweepCursor> sweep_order(const Simulation& sim, Duration delay) {
  std::vector<SweepCursor> order;
  const auto& lidars = sim.scenario().sensors.lidars;
  for (size_t l = 0; l < lidars.size(); ++l) {
    for (int64_t k = 0; k < sim.sweep_count(l); ++k) {
      const Time end = sweep_start(lidars[l], sim.start(), k) + lidars[l].sweep_period();
      order.push_back({l, k, end + delay});
    }
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const SweepCursor& a, const SweepCursor& b) { return a.log_time < b.log_time; });
  return order;
}

Status write_side_files(const Simulation& sim, const SequenceOutput& out, const std::vector<ImuRecord>& imu) {
  if (!out.ground_truth_path.empty()) {
    SLICT_RETURN_IF_ERROR(write_trajectory(out.ground_truth_path, sim.ground_truth(imu), TrajectoryFormat::kTum));
  }
  if (!out.imu_truth_path.empty()) {
    std::string csv = "t,bgx,bgy,bgz,bax,bay,baz\n";
    char line[256];
    for (const ImuRecord& r : imu) {
      const Eigen::Vector3d& g = r.gyro_bias;
      const Eigen::Vector3d& a = r.accel_bias;
      std::snprintf(line, sizeof line, "%.6f,%.9e,%.9e,%.9e,%.9e,%.9e,%.9e\n", r.t_true.seconds(), g.x(), g.y(),
                    g.z(), a.x(), a.y(), a.z());
      csv += line;
    }
    SLICT_RETURN_IF_ERROR(write_text_file(out.imu_truth_path, csv));
  }
  if (!out.calibration_path.empty()) {
    SensorOptions calib = calibration_of(sim.scenario());
    const std::string header = "# slict sensor calibration of simulated scenario '" + sim.scenario().name +
                               "' (seed " + std::to_string(sim.scenario().seed) +
                               "): SensorOptions, interfaces/sensors.hpp\n";
    SLICT_RETURN_IF_ERROR(write_text_file(out.calibration_path, header + options_to_yaml(calib)));
  }
  if (!out.scenario_path.empty()) {
    ScenarioOptions scenario = sim.scenario();
    const std::string header = "# slict_sim scenario (ScenarioOptions, tools/sim/include/slict/sim/scenario.hpp)\n";
    SLICT_RETURN_IF_ERROR(write_text_file(out.scenario_path, header + options_to_yaml(scenario)));
  }
  return ok_status();
}

}  // namespace

msgs::CloudLayout cloud_layout(const SimLidarOptions& options) {
  msgs::CloudLayout layout;
  switch (options.layout) {
    case PointLayout::kOuster: layout.time = msgs::CloudTimeConvention::kOusterT; break;
    case PointLayout::kVelodyne: layout.time = msgs::CloudTimeConvention::kVelodyneTime; break;
    case PointLayout::kLivox: layout.time = msgs::CloudTimeConvention::kLivoxOffsetTime; break;
    case PointLayout::kHesai: layout.time = msgs::CloudTimeConvention::kHesaiTimestamp; break;
    case PointLayout::kNoTime: layout.time = msgs::CloudTimeConvention::kNone; break;
  }
  layout.intensity_datatype = msgs::PointFieldMsg::kFloat32;
  layout.ring = true;
  layout.stamp_position = options.stamp_position;
  layout.relative_to_sweep_start = options.times_from_sweep_start();
  layout.sweep_period = options.sweep_period();
  return layout;
}

Status write_text_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return make_error(ErrorCode::kIo, path + ": cannot open for writing");
  f << text;
  f.close();
  if (!f) return make_error(ErrorCode::kIo, path + ": write failed");
  return ok_status();
}

Result<SequenceStats> write_sequence(const Simulation& sim, const SequenceOutput& out) {
  const auto t_begin = Clock::now();
  const ScenarioOptions& s = sim.scenario();
  SequenceStats stats;
  stats.sweeps.assign(s.sensors.lidars.size(), 0);
  stats.points.assign(s.sensors.lidars.size(), 0);
  stats.beams.assign(s.sensors.lidars.size(), 0);
  double simulate = 0.0;
  auto t_sim = Clock::now();
  const std::vector<ImuRecord> imu = sim.imu();
  simulate += seconds_since(t_sim);
  stats.imu_samples = imu.size();
  SLICT_RETURN_IF_ERROR(write_side_files(sim, out, imu));

  SLICT_ASSIGN_OR_RETURN(auto writer, open_writer(out));
  SLICT_ASSIGN_OR_RETURN(const Topics topics, add_topics(*writer, s, out.format));
  const io::Encoding enc = encoding_of(out.format);
  const std::vector<SweepCursor> order = sweep_order(sim, out.lidar_delay);
  size_t next_imu = 0;
  auto write_imu_until = [&](Time limit) -> Status {
    for (; next_imu < imu.size() && imu[next_imu].t_true + out.imu_delay <= limit; ++next_imu) {
      const auto body = io::encode_imu(imu_message(imu[next_imu], s.sensors.imu, static_cast<uint32_t>(next_imu)), enc);
      SLICT_RETURN_IF_ERROR(writer->write(topics.imu, imu[next_imu].t_true + out.imu_delay, body));
    }
    return ok_status();
  };
  for (size_t i = 0; i < order.size(); ++i) {
    const SweepCursor& c = order[i];
    SLICT_RETURN_IF_ERROR(write_imu_until(c.log_time));
    t_sim = Clock::now();
    const SimSweep sweep = sim.sweep(c.lidar, c.index);
    simulate += seconds_since(t_sim);
    const SimLidarOptions& lidar = s.sensors.lidars[c.lidar];
    auto msg = msgs::make_pointcloud2(sweep.cloud, cloud_layout(lidar));
    if (!msg.ok()) return msg.error().wrap(lidar.topic + " sweep " + std::to_string(c.index));
    msg->header.seq = static_cast<uint32_t>(c.index);
    SLICT_RETURN_IF_ERROR(writer->write(topics.lidars[c.lidar], c.log_time, io::encode_pointcloud2(*msg, enc)));
    ++stats.sweeps[c.lidar];
    stats.points[c.lidar] += sweep.cloud.size();
    stats.beams[c.lidar] += sweep.beams;
    if (out.progress) out.progress(i + 1, order.size());
  }
  SLICT_RETURN_IF_ERROR(write_imu_until(Time::from_ns(std::numeric_limits<int64_t>::max())));
  SLICT_RETURN_IF_ERROR(writer->close());
  std::error_code ec;
  stats.bag_bytes = std::filesystem::file_size(out.bag_path, ec);
  stats.simulate_seconds = simulate;
  stats.total_seconds = seconds_since(t_begin);
  return stats;
}

}  // namespace slict::sim
