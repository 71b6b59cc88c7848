#include "slict/interfaces/sensors.hpp"

namespace slict {

void LidarOptions::describe(FieldVisitor& v) {
  v.field("topic", topic, "PointCloud2 topic of this lidar");
  v.choice_enum("kind", kind, {"spinning", "solid_state"}, "scan pattern");
  v.transform("body", "lidar", T_body_lidar,
              "extrinsic: p_body = T_body_lidar p_lidar (or give T_lidar_body, the inverse direction)");
  v.field("time_offset", time_offset, Range::closed(-1.0, 1.0),
          "seconds added to this lidar's stamps to bring them to the body (IMU) clock");
  v.choice_enum("stamp_position", stamp_position, {"start", "end"}, "which instant of the sweep the header stamp names");
  v.field("time_field", time_field, "per-point time field: auto, none, or a field name (t, time, timestamp, offset_time)");
  v.choice_enum("time_unit", time_unit, {"auto", "ns", "us", "ms", "s"}, "unit of the per-point time field");
  v.choice_enum("time_reference", time_reference, {"auto", "relative", "absolute", "sweep_start"},
                "per-point times relative to the header stamp, absolute (Unix), or relative to the sweep start "
                "(differs from relative when stamp_position is end)");
  v.choice_enum("missing_time", missing_time, {"error", "azimuth", "instantaneous"},
                "what to do when a cloud has no per-point time field");
  v.choice_enum("spin_direction", spin_direction, {"ccw", "cw"}, "rotation seen from above, for azimuth-derived times");
  v.field("sweep_period", sweep_period, Range::closed(1e-3, 2.0), "seconds per sweep (0.1 for 10 Hz)");
  v.field("min_range", min_range, Range::non_negative(), "m; closer returns are dropped (and counted)");
  v.field("max_range", max_range, Range::positive(), "m; farther returns are dropped (and counted)");
  v.field("rings", rings, Range::closed(0, 1024), "number of rings (0 = unknown)");
  v.field("elevation_correction_deg", elevation_correction_deg, Range::closed(-5.0, 5.0),
          "deg added to every point's elevation (lidar frame; range and azimuth kept): a calibration error of all "
          "rings, e.g. 0.205 for KITTI's Velodyne data");
}

Status LidarOptions::validate() const {
  if (topic.empty()) return make_error(ErrorCode::kInvalidArgument, "topic: must not be empty");
  if (min_range >= max_range) {
    return make_error(ErrorCode::kInvalidArgument, "min_range (" + std::to_string(min_range) +
                                                       ") must be below max_range (" + std::to_string(max_range) + ")");
  }
  if (time_field.empty()) return make_error(ErrorCode::kInvalidArgument, "time_field: must not be empty (use auto or none)");
  return ok_status();
}

void ImuOptions::describe(FieldVisitor& v) {
  v.field("topic", topic, "sensor_msgs/Imu topic");
  v.transform("body", "imu", T_body_imu, "extrinsic of the IMU in the body frame (identity: the body is the IMU)");
  v.field("time_offset", time_offset, Range::closed(-1.0, 1.0), "seconds added to IMU stamps");
  v.field("rate_hz", rate_hz, Range::closed(1.0, 10000.0), "nominal IMU rate");
  v.field("accel_in_g", accel_in_g, "accelerometer reports g instead of m/s^2");
  v.field("max_gap", max_gap, Range::closed(1e-4, 10.0), "seconds; a longer gap between samples is an IMU gap");
  v.field("gyro_noise", gyro_noise, Range::positive(), "gyro white noise density, rad/s/sqrt(Hz)");
  v.field("accel_noise", accel_noise, Range::positive(), "accelerometer white noise density, m/s^2/sqrt(Hz)");
  v.field("gyro_bias_random_walk", gyro_bias_random_walk, Range::positive(), "rad/s^2/sqrt(Hz)");
  v.field("accel_bias_random_walk", accel_bias_random_walk, Range::positive(), "m/s^3/sqrt(Hz)");
  v.field("gravity", gravity, Range::closed(9.0, 10.5), "local gravity magnitude, m/s^2");
}

void SensorOptions::describe(FieldVisitor& v) {
  v.list("lidars", lidars, "one entry per lidar; the first is lidar id 0");
  v.group("imu", imu, "the IMU");
  v.field("primary_lidar", primary_lidar, Range::closed(0, 255), "index of the lidar whose scans drive the window");
  v.choice_enum("stamp_source", stamp_source, {"header", "receive"},
                "message time: the header stamp (sensor clock) or the bag's record time (receive time)");
}

Status SensorOptions::validate() const {
  if (lidars.empty()) return make_error(ErrorCode::kInvalidArgument, "lidars: at least one lidar is needed");
  if (lidars.size() > 255) return make_error(ErrorCode::kInvalidArgument, "lidars: at most 255 lidars");
  if (static_cast<size_t>(primary_lidar) >= lidars.size()) {
    return make_error(ErrorCode::kInvalidArgument, "primary_lidar: " + std::to_string(primary_lidar) +
                                                       " is not an index of lidars (" + std::to_string(lidars.size()) +
                                                       " given)");
  }
  for (size_t i = 0; i < lidars.size(); ++i) {
    for (size_t j = i + 1; j < lidars.size(); ++j) {
      if (lidars[i].topic == lidars[j].topic) {
        return make_error(ErrorCode::kInvalidArgument, "lidars: lidars " + std::to_string(i) + " and " +
                                                           std::to_string(j) + " share the topic " + lidars[i].topic);
      }
    }
  }
  return ok_status();
}

}  // namespace slict
