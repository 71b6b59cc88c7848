#pragma once
// The whole configuration of a slict run: one YAML file with a group per module. config/*.yaml are
// instances of it (config/README.md lists every key).
#include "slict/interfaces/delivery_options.hpp"
#include "slict/interfaces/options.hpp"
#include "slict/interfaces/sensors.hpp"
#include "slict/loop/options.hpp"
#include "slict/mapping/surfel_map_options.hpp"
#include "slict/odometry/estimator_options.hpp"
#include "slict/odometry/front_end_options.hpp"
#include "slict/odometry/preintegration.hpp"

namespace slict::app {

/// Several robots on one map (ARCHITECTURE.md "Several robots"): which robot's odometry frame is the map frame.
struct FleetOptions final : Options {
  int anchor_robot = -1;  // the map frame's robot; -1: the first of the servers' --robots (default robot 0)

  void describe(FieldVisitor& v) override;
};

struct SystemOptions final : Options {
  SensorOptions sensors;
  odometry::FrontEndOptions frontend;
  mapping::SurfelMapOptions map;
  odometry::EstimatorOptions odometry;
  loop::LoopOptions loop;
  DeliveryOptions delivery;
  FleetOptions fleet;

  void describe(FieldVisitor& v) override;
};

/// The IMU noise of the sensor configuration, as the preintegration takes it.
odometry::ImuNoise imu_noise(const ImuOptions& imu);

}  // namespace slict::app
