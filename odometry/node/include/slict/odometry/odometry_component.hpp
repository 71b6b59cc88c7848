#pragma once
// The odometry as a DDS component (ARCHITECTURE.md): subscribes the configured lidar topics (PointCloud2) and
// the IMU topic, runs the synchroniser and the estimator message by message (the same library calls as
// slict_offline), and publishes
//   <ns>/odometry   nav_msgs/Odometry of every scan's newest state (the estimator's latest estimate, as
//                   slict_offline's odometry.tum), in the current odometry frame
//   /tf             odom -> body of the same state
//   <ns>/path       nav_msgs/Path of the keyframes' corrected poses (frame "map"), at every new keyframe and
//                   correction
//   <ns>/keyframes  slict_msgs/Keyframe of every keyframe, tagged with the robot id and its odometry frame
// and applies the corrections on <ns>/corrected_poses of its robot whenever they arrive (between two scans; of
// several waiting together the newest alone, each carrying the whole state).
// With delivery.keep_until_acknowledged (the default) it keeps every keyframe it published until every server
// of delivery.acknowledged_by (the map server, the loop server, or both) acknowledged it on <ns>/keyframe_acks
// (committed to its store; the loop server without a store: in its pose graph), and publishes the waiting ones
// again: all of them when a reader of <ns>/keyframes matched (a server started or restarted), one that a
// server it heard from did not acknowledge while it acknowledged nothing for delivery.resend_interval
// (resend_policy.hpp); at most
// delivery.max_unacknowledged keyframes and max_unacknowledged_mb MiB of clouds wait (past either the oldest
// is dropped: counted as lost). A server waited for that is down, unreachable, frozen or restarting therefore
// gets every keyframe once it is back. Its stop waits (bounded) only for the servers it heard from.
// Constructed from a participant, an executor and options: no main, no globals; several can share a process.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "slict/dds/executor.hpp"
#include "slict/dds/keyframe_codec.hpp"
#include "slict/dds/participant.hpp"
#include "slict/dds/qos.hpp"
#include "slict/interfaces/delivery_options.hpp"
#include "slict/interfaces/sensors.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/mapping/surfel_map_options.hpp"
#include "slict/odometry/estimator.hpp"
#include "slict/odometry/estimator_options.hpp"
#include "slict/odometry/preintegration.hpp"
#include "slict/odometry/sync.hpp"
#include "slict/odometry/world_correction.hpp"

namespace slict::odometry {

struct OdometryComponentOptions {
  SensorOptions sensors;
  SyncOptions sync;                 // FrontEndOptions::sync_options(sensors, false), as slict_offline
  EstimatorOptions estimator;
  mapping::SurfelMapOptions map;
  ImuNoise imu_noise;
  double gravity = 9.80665;
  CorrectionOptions correction;     // how a correction moves the window (loop.apply)
  uint32_t robot_id = 0;
  std::string ns = "/slict";        // topic namespace of the outputs and corrections
  std::string odom_frame = "odom";
  std::string body_frame = "body";
  /// kSensorData for live drivers (best effort); kPlayback to receive every sample of slict_play.
  dds::QosProfile sensor_qos = dds::QosProfile::kSensorData;
  dds::KeyframeCloudEncoding keyframe_encoding = dds::KeyframeCloudEncoding::kPlain;
  /// Sensor messages are held until every stream has caught up with them (then the order is slict_offline's:
  /// by delivery time), or until the newest is this far past them in data time (a stream that stopped, or a
  /// lidar whose large messages lag the IMU's in transport).
  Duration reorder_window = Duration::seconds(2);
  bool publish_path = true;
  /// When set: every published state (the stamp as the sensors gave it, the pose as <ns>/odometry has it) is
  /// appended to this TUM file as it is published (slict_odometry --out DIR: DIR/odometry.tum). The
  /// component keeps no state once it is published, with or without a file.
  std::string trajectory_path;
  DeliveryOptions delivery;          // acknowledgements and re-sending (keep_until_acknowledged and below)
  /// Called (on the executor's thread) whenever the number of publishers a sensor reader is matched with
  /// changes, with its topic (rt/...) and the new number: a driver seen, gone, or a second publisher. Checked
  /// every 100 ms. What a user needs to tell "no driver discovered" (a QoS or domain mismatch) from "no data".
  std::function<void(const std::string& topic, uint32_t publishers)> on_sensor_publishers;
};

/// A forward step of a stream's stamps longer than this may be a step of its clock (clock_steps.hpp: it is
/// one when no other stream's samples went on through it); a step back by more than reorder_window always is.
/// A clock step is taken out of the stream's stamps, so that its data goes on where it was; a shorter step is
/// a gap (the synchroniser counts IMU gaps, the component lidar gaps).
inline constexpr Duration kClockJumpForward = Duration::milliseconds(5000);

/// What the component counted; every bad input is in here, never a crash.
struct OdometryComponentStats {
  uint64_t clouds = 0, imu = 0;              // samples received
  uint64_t bad_clouds = 0, bad_imu = 0;      // failed to decode (layout, NaN IMU values, ...)
  uint64_t out_of_order_clouds = 0, out_of_order_imu = 0;  // earlier stamps than the stream's newest (reordered),
                                                           // or late (passed on; the synchroniser takes or drops them)
  uint64_t duplicate_clouds = 0, duplicate_imu = 0;        // the stream's newest stamp again: dropped
  uint64_t lidar_gaps = 0;                   // a scan more than 2.5 sweep periods after its lidar's previous one,
                                             // or, at the end, the IMU's data that long after its lidar's last scan
                                             // (two or more missing; a reordered scan is no gap)
  uint64_t clock_jumps = 0;                  // clock steps taken out of a stream's stamps: back by more than
                                             // reorder_window, or forward by more than kClockJumpForward with
                                             // no other stream's samples inside the step
  uint64_t stray_clouds = 0, stray_imu = 0;  // stamped off their stream's clock between samples on it (a second
                                             // publisher, a wild stamp): dropped, never taken as a clock step
  SyncStatistics sync;                       // the synchroniser's counts: scans and samples duplicate, late,
                                             // early, expired; IMU gaps; bundles (sync.hpp)
  uint64_t skipped_scans = 0;                // bundles the estimator could not use (no IMU across them)
  uint64_t scans = 0;                        // scans the estimator completed
  uint64_t keyframes = 0;                    // keyframes made (queued for publishing)
  uint64_t keyframes_evicted = 0;            // of those, left the odometry's own map (keyframes.max_in_map)
  uint64_t unpublishable_keyframes = 0;      // made but not encodable (no cloud, a point time beyond int32 ns)
  uint64_t keyframes_published = 0;
  uint64_t publish_retries = 0;
  // With delivery.keep_until_acknowledged:
  uint64_t keyframes_acknowledged = 0;       // by every server of delivery.acknowledged_by (each keyframe once)
  uint64_t acknowledged_by_map_server = 0;   // first acknowledgements of a waiting keyframe by each server waited
  uint64_t acknowledged_by_loop_server = 0;  // for (copies' acknowledgements are not counted)
  uint64_t keyframes_resent = 0;             // publications after the first (resend_policy.hpp says when)
  uint64_t keyframes_resent_lost = 0;        // of those, because a server acknowledged a later keyframe
  uint64_t keyframes_resent_new_reader = 0;  // of those, because a reader (a server restarted) matched
  uint64_t keyframes_unacknowledged = 0;     // waiting now
  uint64_t max_unacknowledged = 0;           // the most that waited at once
  uint64_t keyframes_lost = 0;               // dropped unacknowledged (more than max_unacknowledged waited)
  uint64_t corrections_applied = 0, corrections_stale = 0, corrections_other_robot = 0, corrections_bad = 0;
  uint64_t corrections_superseded = 0;  // not applied: a newer one for this robot waited beside it
  uint64_t degenerate_scans = 0;
  uint64_t trajectory_errors = 0;           // states not written to trajectory_path (non-finite, failed write)
  std::string trajectory_error;             // the first of those, in words
  // A static start measured the IMU's white noise above the configured densities (InitOptions::
  // noise_floor_ratio): the densities the estimator uses instead (0: the configured ones are used).
  double gyro_noise_raised_to = 0, accel_noise_raised_to = 0;
  std::string first_error, last_error;       // the first and the latest bad sample or failure, in words
};

class OdometryComponent {
 public:
  static Result<std::unique_ptr<OdometryComponent>> create(std::shared_ptr<dds::Participant> participant,
                                                           dds::Executor& executor, OdometryComponentOptions options);
  ~OdometryComponent();

  /// End of data (after the executor stopped): scans still buffered are processed, the last keyframes
  /// published (waiting at most `flush` for slow subscribers; with keep_until_acknowledged, at most `flush` for
  /// the acknowledgements of every waiting keyframe, re-sending as the executor would). Idempotent.
  Status finish(Duration flush = Duration::seconds(2));

  OdometryComponentStats stats() const;
  /// The estimator (after finish()). Its stamps are internal: a stream's clock steps taken out
  /// (kClockJumpForward); received_stamp() gives the stamp as the sensors gave it, which is what the component
  /// publishes. Its final and latest states are forgotten as they are published (Estimator::forget_states()).
  Time received_stamp(Time internal) const;
  const Estimator& estimator() const;
  /// "odometry: 600 scans, 60 keyframes (60 published), 1 correction applied; bad: 0 clouds, 0 imu; ..."
  std::string summary() const;

 private:
  struct Impl;
  explicit OdometryComponent(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slict::odometry
