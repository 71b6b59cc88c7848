#include "slict/app/system_options.hpp"

namespace slict::app {

void SystemOptions::describe(FieldVisitor& v) {
  v.group("sensors", sensors, "lidars, IMU and their conventions");
  v.group("frontend", frontend, "synchronisation timing, IMU propagation and deskew");
  v.group("map", map, "the multi-scale surfel map (odometry's replica and the global map)");
  v.group("odometry", odometry, "the sliding-window estimator");
  v.group("loop", loop, "loop closure: candidates, ICP, acceptance, pose graph, applying corrections");
  v.group("delivery", delivery, "keyframe acknowledgements, re-sending, the keyframe store's durability");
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
