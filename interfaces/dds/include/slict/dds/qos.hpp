#pragma once
// QoS profiles, named after ROS 2's where ROS 2 has one (rclcpp's SensorDataQoS, default), so that a ROS 2
// node with the matching profile exchanges data with slict. Both sides of a topic use the same profile.
#include <dds/dds.h>

namespace slict::dds {

enum class QosProfile {
  kSensorData,   // best effort, volatile, keep last 5 (ROS 2 sensor data): live lidar and IMU
  kKeyframes,    // reliable, volatile, keep all: no keyframe may be lost
  kCorrections,  // reliable, transient local, keep last 16: a late joiner gets the latest corrections
  kOdometry,     // reliable, volatile, keep last 10 (ROS 2 default): odometry, path, tf
  kPlayback,     // reliable, volatile, keep all: recorded data replayed, no sample may be dropped
  kMapSnapshot,  // reliable, transient local, keep last 1: the latest map for late joiners
  kServices,     // reliable, volatile, keep all: request/reply topics
};

const char* to_string(QosProfile profile);

/// A new QoS object for `profile` (the caller deletes it with dds_delete_qos). Reliable profiles block a
/// writer at most `max_blocking` when a reader's history is full, then the write fails with a timeout.
dds_qos_t* make_qos(QosProfile profile);

}  // namespace slict::dds
