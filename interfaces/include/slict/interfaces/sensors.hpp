#pragma once
// Sensor conventions, explicit in the configuration (config/README.md documents each key).
// Real data differs in every one of these; none is guessed silently.
#include <string>
#include <vector>

#include "slict/interfaces/options.hpp"
#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/time.hpp"

namespace slict {

enum class LidarKind { kSpinning = 0, kSolidState = 1 };
/// Which instant of the sweep the message header stamp names.
enum class StampPosition { kStart = 0, kEnd = 1 };
/// Unit of the per-point time field. kAuto uses the driver convention of the field's name:
/// `t` (Ouster) ns, `offset_time` (Livox) ns, `time`/`timestamp` (Velodyne, Hesai) seconds.
enum class PointTimeUnit { kAuto = 0, kNanoseconds = 1, kMicroseconds = 2, kMilliseconds = 3, kSeconds = 4 };
/// Whether per-point times are relative to the header stamp, relative to the sweep start, or absolute
/// (Unix) times. kAuto decides per cloud: values larger than 1e6 s after conversion to seconds are
/// absolute, else relative to the header stamp. kSweepStart differs from kRelative only for end-stamped
/// clouds: some Ouster drivers stamp the header at the sweep end but count `t` from the sweep start
/// (NTU VIRAL).
enum class PointTimeReference { kAuto = 0, kRelative = 1, kAbsolute = 2, kSweepStart = 3 };
/// What to do when a cloud has no per-point time field.
enum class MissingPointTime { kError = 0, kAzimuth = 1, kInstantaneous = 2 };
enum class SpinDirection { kCounterClockwise = 0, kClockwise = 1 };

struct LidarOptions final : Options {
  std::string topic = "/lidar/points";
  LidarKind kind = LidarKind::kSpinning;
  Pose T_body_lidar;                 // p_body = T_body_lidar * p_lidar
  Duration time_offset;              // t_body_clock = t_lidar_stamp + time_offset
  StampPosition stamp_position = StampPosition::kStart;
  std::string time_field = "auto";   // "auto" (t, time, timestamp, offset_time), a field name, or "none"
  PointTimeUnit time_unit = PointTimeUnit::kAuto;
  PointTimeReference time_reference = PointTimeReference::kAuto;
  MissingPointTime missing_time = MissingPointTime::kError;
  SpinDirection spin_direction = SpinDirection::kCounterClockwise;  // for azimuth-derived times
  Duration sweep_period = Duration::milliseconds(100);
  double min_range = 0.5;            // m; closer returns (and zero points) are dropped and counted
  double max_range = 200.0;          // m
  int rings = 0;                     // 0 = unknown / not needed
  /// deg added to every point's elevation in the lidar frame (a rotation about the horizontal axis across the
  /// ray, range and azimuth kept): a ring calibration error common to the lasers, such as KITTI's HDL-64E data.
  double elevation_correction_deg = 0;

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

struct ImuOptions final : Options {
  std::string topic = "/imu/data";
  Pose T_body_imu;                   // the body frame is the IMU frame by default
  Duration time_offset;              // t_body_clock = t_imu_stamp + time_offset
  double rate_hz = 200.0;            // nominal rate, for gap detection
  bool accel_in_g = false;           // some drivers (Livox built-in IMU) report g, not m/s^2
  Duration max_gap = Duration::milliseconds(100);  // a longer gap is reported as an IMU gap
  // Continuous-time noise densities and bias random walks (VN100-like defaults, METHOD.md).
  double gyro_noise = 1.7e-4;        // rad/s/sqrt(Hz)
  double accel_noise = 2.0e-3;       // m/s^2/sqrt(Hz)
  double gyro_bias_random_walk = 1.0e-5;   // rad/s^2/sqrt(Hz)
  double accel_bias_random_walk = 1.0e-4;  // m/s^3/sqrt(Hz)
  double gravity = 9.80665;          // m/s^2

  void describe(FieldVisitor& v) override;
};

/// Which clock names a message's time: the header stamp (the sensor's) or the bag's record time
/// (the receive time, late by transport delay).
enum class StampSource { kHeader = 0, kReceive = 1 };

struct SensorOptions final : Options {
  std::vector<LidarOptions> lidars = std::vector<LidarOptions>(1);
  ImuOptions imu;
  int primary_lidar = 0;             // index of the lidar whose scans drive the window
  StampSource stamp_source = StampSource::kHeader;

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

}  // namespace slict
