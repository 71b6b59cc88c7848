#pragma once
// The loop server as a DDS component (ARCHITECTURE.md): subscribes <ns>/keyframes of every robot, runs one
// pose graph for all of them (loop::FleetCorrector: the anchor robot's frame is the map frame, another robot is
// relocalised into it, then loops within and between robots) on every keyframe as it arrives, and publishes
// every Correction (a robot's relocalisation, or every robot's after an accepted loop) on <ns>/corrected_poses
// (reliable, transient local). With one robot it is the loop closer slict_offline runs.
//
// Correction ids. A correction's id is the closer's sequence number plus a base taken from the wall clock
// when the component first starts (milliseconds << 20), so the corrections of a restarted loop server supersede
// those of the one before it.
// Persistence (store_path): every keyframe received is committed to a keyframe store (keyframe_store.hpp), before
// it is used, with the id base in its meta table; at most `cached_clouds` keyframes' points then stay in memory
// in the loop closer and as many in the relocaliser, the others made again from the store's clouds when needed
// (points_cache.hpp). Created on an existing store, the component replays the stored keyframes through
// a fresh pose graph in the order they arrived (the closer is deterministic: the same loops, the same pose
// graph, the same sequence numbers), keeps the id base, and republishes each robot's last correction; so its next
// correction continues its predecessor's world alignment and numbering. Without a store a restarted server
// starts a new pose graph from the keyframes it receives from then on.
// Acknowledgements: each keyframe, once committed to the store (without a store: once in the pose graph, or
// held by it for a robot's relocalisation), is acknowledged on <ns>/keyframe_acks as the loop server's
// (KeyframeAck_ acknowledger 2), and again for each copy that arrives after; an odometry that waits for the
// loop server (delivery.acknowledged_by) re-sends it until then. A copy is never used twice (ids are kept).
// Order: a robot's keyframes go into the pose graph in id order (the order the odometry made them), as a
// server that never stopped received them: a keyframe that arrives before a lower id (re-sent copies of the
// ones a frozen or restarted server missed come after newer ones) waits for it; once the id due has been due
// gap_wait (the clock restarts whenever an id goes in) and the reader holds nothing more, the missing ids
// are given up and one that comes later goes in late (counted). So a loop server that was away
// while keyframes were made ends with the pose graph and corrections of one that never stopped.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "slict/dds/executor.hpp"
#include "slict/dds/participant.hpp"
#include "slict/interfaces/correction.hpp"
#include "slict/interfaces/delivery_options.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/loop/fleet_corrector.hpp"
#include "slict/loop/options.hpp"

namespace slict::loop {

struct LoopComponentOptions {
  LoopOptions loop;
  std::string ns = "/slict";
  /// Robots whose keyframes are used; empty: every robot.
  std::vector<uint32_t> robots;
  /// The robot whose odometry frame is the map frame (FleetCorrector).
  uint32_t anchor_robot = 0;
  /// The base of correction ids (0: from the store, else from the wall clock at start; header comment).
  uint64_t correction_id_base = 0;
  std::string store_path;  // keyframe store (empty: none, nothing persists)
  StoreSyncPolicy store_sync = StoreSyncPolicy::kFull;
  /// How long a keyframe that arrived before a lower id of its robot waits for it (delivery.gap_wait; zero:
  /// keyframes go in as they arrive).
  Duration gap_wait = DeliveryOptions{}.gap_wait;
  /// With a store: at most this many keyframes' points in memory in the loop closer and as many in the
  /// relocaliser (the most recently used); the others are made again from the clouds in the store when a
  /// registration needs them. 0: all stay in memory; without a store all stay in memory whatever it says.
  size_t cached_clouds = static_cast<size_t>(kDefaultCachedClouds);
};

struct LoopComponentStats {
  uint64_t keyframes = 0;          // received and used
  uint64_t bad_keyframes = 0;      // failed to decode, or refused by the loop closer
  uint64_t duplicate_keyframes = 0;  // an id already received from that robot
  uint64_t other_robots = 0;       // keyframes of robots not in LoopComponentOptions::robots
  uint64_t searched = 0, loops = 0, corrections = 0;
  uint64_t inter_robot_loops = 0;  // accepted loops between two robots' keyframes (counted in loops too)
  uint64_t relocalization_attempts = 0, relocalizations = 0;
  uint64_t restored = 0;           // keyframes replayed from the store at start
  uint64_t store_errors = 0;       // keyframes that could not be stored
  uint64_t acks = 0;               // acknowledgements sent (taken keyframes, and again for their copies)
  uint64_t waiting = 0;            // keyframes waiting now for a lower id of their robot
  uint64_t late_keyframes = 0;     // taken after higher ids of their robot (their wait was given up)
  uint64_t ids_given_up = 0;       // ids whose wait (gap_wait) ran out before they came
  double search_s = 0;
  std::string last_error;
};

class LoopComponent {
 public:
  static Result<std::unique_ptr<LoopComponent>> create(std::shared_ptr<dds::Participant> participant,
                                                       dds::Executor& executor, LoopComponentOptions options);
  ~LoopComponent();

  /// After the executor stopped: takes what the keyframe reader still holds, as if it had just arrived (each
  /// goes into the pose graph and the store, is acknowledged, and its corrections are published), so a
  /// stopped server has every keyframe delivered to it before the stop.
  void finish();
  LoopComponentStats stats() const;
  /// Per robot: every keyframe's pose-graph pose (in insertion order). Call after the executor stopped.
  std::map<uint32_t, std::vector<std::pair<uint64_t, Pose>>> poses() const;
  /// The pose graph of every robot, the robots' states and the edges between robots, after the executor stopped.
  const FleetCorrector& fleet() const;
  std::string summary() const;

 private:
  struct Impl;
  explicit LoopComponent(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slict::loop
