#pragma once
// The odometry front-end's keys as a system configuration exposes them (METHOD.md step 1, the
// synchroniser). The per-lidar extrinsics, sweep periods and the IMU's max_gap come from SensorOptions, so
// they are not repeated here; sync_options() combines the two. The estimator propagates its states by
// preintegration (with sensors.imu.gravity) and deskews with its own continuous-time states, so the
// stand-alone propagation and deskew functions' options (imu_propagation.hpp, deskew.hpp) are not keys
// of a system configuration.
#include "slict/interfaces/options.hpp"
#include "slict/interfaces/sensors.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/odometry/sync.hpp"

namespace slict::odometry {

struct FrontEndOptions final : Options {
  Duration max_latency = SyncOptions().max_latency;
  Duration scan_gap_tolerance = SyncOptions().scan_gap_tolerance;
  Duration max_lead = SyncOptions().max_lead;
  Duration buffer_duration = SyncOptions().buffer_duration;

  void describe(FieldVisitor& v) override;
  Status validate() const override;

  /// SyncOptions from the sensors (see sync_options_from_sensors) with this struct's timing keys.
  SyncOptions sync_options(const SensorOptions& sensors, bool apply_time_offsets) const;
};

}  // namespace slict::odometry
