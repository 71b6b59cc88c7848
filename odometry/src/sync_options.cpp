// Options of the synchroniser (sync.hpp) and their derivation from the sensor configuration.
#include <string>

#include "slict/odometry/sync.hpp"

namespace slict::odometry {
namespace {

Status check_positive(const char* key, Duration d) {
  if (d.ns() > 0) return ok_status();
  return make_error(ErrorCode::kInvalidArgument,
                    std::string(key) + ": must be positive (got " + std::to_string(d.seconds()) + " s)");
}

std::string seconds_text(Duration d) { return std::to_string(d.seconds()) + " s"; }

}  // namespace

void LidarStreamOptions::describe(FieldVisitor& v) {
  v.transform("body", "lidar", T_body_lidar, "extrinsic: p_body = T_body_lidar p_lidar");
  v.field("time_offset", time_offset, Range::closed(-1.0, 1.0),
          "seconds added to this lidar's cloud stamps (0 when the clouds are already in the body clock)");
  v.field("sweep_period", sweep_period, Range::closed(1e-3, 2.0),
          "seconds one scan of this lidar spans: a scan stamped s means the stream has reached s + sweep_period");
  v.field("elevation_correction_deg", elevation_correction_deg, Range::closed(-5.0, 5.0),
          "deg added to every point's elevation in the lidar frame, before the extrinsic");
}

void SyncOptions::describe(FieldVisitor& v) {
  v.list("lidars", lidars, "one entry per lidar, in the order of the sensor configuration");
  v.field("primary_lidar", primary_lidar, Range::closed(0, 254), "index of the lidar whose scans drive the window");
  v.field("window_period", window_period, Range::closed(1e-3, 2.0),
          "seconds; Delta, the primary lidar's sweep period: bundle k holds [t_k - Delta, t_k)");
  v.field("max_latency", max_latency, Range::closed(0.0, 10.0),
          "seconds the primary may run ahead of a bundle's end before it is emitted without the streams that "
          "have not covered it");
  v.field("scan_gap_tolerance", scan_gap_tolerance, Range::closed(0.0, 1.0),
          "seconds; holes this small between a lidar's consecutive scans (stamp jitter) still count as covered");
  v.field("imu_max_gap", imu_max_gap, Range::closed(1e-4, 10.0), "seconds; a longer IMU step flags the bundle");
  v.field("max_lead", max_lead, Range::closed(1e-3, 3600.0),
          "seconds; a message this far ahead of every stream is early (dropped unless the next one confirms it)");
  v.field("buffer_duration", buffer_duration, Range::closed(1e-2, 3600.0),
          "seconds of data kept per stream before unused data is dropped");
}

Status SyncOptions::validate() const {
  if (lidars.empty()) return make_error(ErrorCode::kInvalidArgument, "lidars: at least one lidar is needed");
  if (lidars.size() > 255) return make_error(ErrorCode::kInvalidArgument, "lidars: at most 255 lidars");
  if (primary_lidar < 0 || static_cast<size_t>(primary_lidar) >= lidars.size()) {
    return make_error(ErrorCode::kInvalidArgument, "primary_lidar: " + std::to_string(primary_lidar) +
                                                       " is not an index of lidars (" +
                                                       std::to_string(lidars.size()) + " given)");
  }
  for (size_t i = 0; i < lidars.size(); ++i) {
    const std::string where = "lidars[" + std::to_string(i) + "]";
    const Status s = check_positive("sweep_period", lidars[i].sweep_period);
    if (!s.ok()) return s.error().wrap(where);
    if (lidars[i].sweep_period > Duration::seconds(2.0)) {
      return make_error(ErrorCode::kInvalidArgument, where + ": sweep_period: at most 2 s, got " +
                                                         seconds_text(lidars[i].sweep_period));
    }
    if (lidars[i].time_offset > Duration::seconds(3600.0) || lidars[i].time_offset < -Duration::seconds(3600.0)) {
      return make_error(ErrorCode::kInvalidArgument, where + ": time_offset: at most one hour either way, got " +
                                                         seconds_text(lidars[i].time_offset));
    }
  }
  SLICT_RETURN_IF_ERROR(check_positive("window_period", window_period));
  if (window_period > Duration::seconds(2.0)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "window_period: at most 2 s (per-point dt_ns is int32), got " + seconds_text(window_period));
  }
  if (max_latency.ns() < 0) return make_error(ErrorCode::kInvalidArgument, "max_latency: must not be negative");
  if (scan_gap_tolerance.ns() < 0) {
    return make_error(ErrorCode::kInvalidArgument, "scan_gap_tolerance: must not be negative");
  }
  SLICT_RETURN_IF_ERROR(check_positive("imu_max_gap", imu_max_gap));
  SLICT_RETURN_IF_ERROR(check_positive("max_lead", max_lead));
  if (buffer_duration < max_latency + window_period * 2) {
    return make_error(ErrorCode::kInvalidArgument, "buffer_duration (" + seconds_text(buffer_duration) +
                                                       ") must be at least max_latency + 2 window_period (" +
                                                       seconds_text(max_latency + window_period * 2) + ")");
  }
  return ok_status();
}

SyncOptions sync_options_from_sensors(const SensorOptions& sensors, bool apply_time_offsets) {
  SyncOptions options;
  options.lidars.resize(sensors.lidars.size());
  for (size_t i = 0; i < sensors.lidars.size(); ++i) {
    options.lidars[i].T_body_lidar = sensors.lidars[i].T_body_lidar;
    options.lidars[i].time_offset = apply_time_offsets ? sensors.lidars[i].time_offset : Duration();
    options.lidars[i].sweep_period = sensors.lidars[i].sweep_period;
    options.lidars[i].elevation_correction_deg = sensors.lidars[i].elevation_correction_deg;
  }
  options.primary_lidar = sensors.primary_lidar;
  const size_t primary = static_cast<size_t>(sensors.primary_lidar);
  if (sensors.primary_lidar >= 0 && primary < sensors.lidars.size()) {
    options.window_period = sensors.lidars[primary].sweep_period;
  }
  options.imu_max_gap = sensors.imu.max_gap;
  return options;
}

}  // namespace slict::odometry
