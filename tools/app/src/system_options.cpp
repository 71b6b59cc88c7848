#include "slict/app/system_options.hpp"

namespace slict::app {

void FleetOptions::describe(FieldVisitor& v) {
  v.field("anchor_robot", anchor_robot, Range::closed(-1, 1000000),
          "robot whose odometry frame is the shared map frame (the others are relocalised into it); -1: the first "
          "robot the map and loop servers serve (--robots)");
}

void SystemOptions::describe(FieldVisitor& v) {
  v.group("sensors", sensors, "lidars, IMU and their conventions");
  v.group("frontend", frontend, "synchronisation timing, IMU propagation and deskew");
  v.group("map", map, "the multi-scale surfel map (odometry's replica and the global map)");
  v.group("odometry", odometry, "the sliding-window estimator");
  v.group("loop", loop, "loop closure: candidates, ICP, acceptance, pose graph, applying corrections");
  v.group("delivery", delivery, "keyframe acknowledgements, re-sending, the keyframe store's durability");
  v.group("fleet", fleet, "several robots on one map");
}

odometry::ImuNoise imu_noise(const ImuOptions& imu) {
  odometry::ImuNoise n;
  n.gyro_noise = imu.gyro_noise;
  n.accel_noise = imu.accel_noise;
  n.gyro_bias_random_walk = imu.gyro_bias_random_walk;
  n.accel_bias_random_walk = imu.accel_bias_random_walk;
  return n;
}

}  // namespace slict::app
