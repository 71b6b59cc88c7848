#pragma once
// Several robots on one map, as the loop server runs them (ARCHITECTURE.md "Several robots"): one pose graph for
// every robot (loop_closer.hpp), with the map frame defined by the anchor robot.
//
// - The anchor robot's odometry frame 0 is the map frame: its keyframes enter the graph at once.
// - Another robot's keyframes are held (kept, counted, not in the graph) until its transform into the map frame
//   is known. Each held keyframe is a relocalisation query (relocalizer.hpp) against the map keyframes of the
//   robots already in the map frame, until one succeeds: then the robot's frame 0 goes into the map frame at
//   T_map_first = T_map_body(query) * T_first_body(query)^-1, its held keyframes enter the graph in order, a
//   relocalisation edge (the found pose relative to the matched map keyframe, its information the inverse of
//   the relocalisation covariance) ties its chain to the graph, and a Correction for the robot says where its
//   frame now is (T_world_epoch = T_map_first * T_first_epoch).
// - From then on its keyframes are searched for loops against every robot's keyframes; an accepted loop
//   re-solves the one graph and gives a Correction for every robot in the map frame.
// Corrections carry one increasing sequence over all robots. Deterministic for the same keyframes in the same
// order (the relocaliser is).
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "slict/interfaces/correction.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/loop/loop_closer.hpp"
#include "slict/loop/options.hpp"
#include "slict/loop/relocalizer.hpp"

namespace slict::loop {

enum class RobotState { kWaiting = 0, kLocalised = 1 };

struct FleetRobotStatus {
  uint32_t robot = 0;
  RobotState state = RobotState::kWaiting;  // the anchor is localised from its first keyframe
  size_t keyframes = 0;                     // in the pose graph
  size_t held = 0;                          // waiting for the robot's relocalisation
  size_t attempts = 0;                      // relocalisations tried (loop.relocalization.retry_distance apart)
  Pose T_map_first;                         // the robot's odometry frame 0 in the map frame (when localised)
  /// Of the relocalised pose (relocalizer.hpp: [phi; rho], body frame); zero for the anchor.
  Matrix6d covariance = Matrix6d::Zero();
  std::string reason;                       // of the last relocalisation attempt
};

/// A relocalisation edge or an accepted loop edge of the graph (within one robot or between two).
struct FleetEdge {
  uint32_t from_robot = 0, to_robot = 0;
  uint64_t from_id = 0, to_id = 0;
  Pose T_from_to;                           // measured
  bool relocalization = false;              // a relocalisation edge; otherwise an accepted loop
};

struct FleetUpdate {
  LoopResult result;                                     // the loop search (when the robot is in the map frame)
  std::optional<RelocalizationResult> relocalization;    // when the keyframe was a relocalisation query
  std::vector<Correction> corrections;                   // one per robot whose frame or poses changed
};

class FleetCorrector {
 public:
  /// Fails when the options are invalid (naming the key).
  static Result<FleetCorrector> create(const LoopOptions& options, uint32_t anchor_robot);

  /// A keyframe as an odometry emitted it (T_world_body in frame keyframe.frame, a deskewed body-frame cloud),
  /// of any robot. A keyframe without a cloud, with a bad frame, a non-finite pose or an id of its robot
  /// given before is an error and changes nothing.
  Result<FleetUpdate> add_keyframe(const Keyframe& keyframe);

  uint32_t anchor() const { return anchor_; }
  /// Every robot heard of, in id order.
  std::vector<FleetRobotStatus> robots() const;
  const LoopCloser& closer() const { return closer_; }
  const Relocalizer& relocalizer() const { return relocalizer_; }
  /// At most `max_in_memory` keyframes' points in memory in the loop closer and as many in the relocaliser
  /// (0: all); the others are made again from `loader` (keys: fleet_key(robot, id)) when needed.
  void bound_points(const PointsLoader& loader, size_t max_in_memory) {
    closer_.bound_points(loader, max_in_memory);
    relocalizer_.bound_points(loader, max_in_memory);
  }
  /// Every relocalisation edge and accepted loop edge, in the order they were added.
  const std::vector<FleetEdge>& edges() const { return edges_; }

 private:
  struct Robot {
    FleetRobotStatus status;
    OdometryFrame newest;
    std::vector<Keyframe> held;
    std::optional<Eigen::Vector3d> last_tried;  // position of the last relocalisation query (its odometry frame)
  };

  FleetCorrector(LoopCloser closer, Relocalizer relocalizer, uint32_t anchor)
      : closer_(std::move(closer)), relocalizer_(std::move(relocalizer)), anchor_(anchor) {}
  /// Inserts into the graph (searching for loops when `search`) and into the relocaliser's map.
  Result<LoopResult> enter(const Keyframe& keyframe, bool search);
  Status relocalize(Robot& robot, FleetUpdate& update);
  Status sync_relocalizer();
  Correction correction_for(uint32_t robot);

  LoopCloser closer_;
  Relocalizer relocalizer_;
  uint32_t anchor_ = 0;
  std::map<uint32_t, Robot> robots_;
  std::vector<FleetEdge> edges_;
  bool relocalizer_stale_ = false;  // graph poses changed since the relocaliser's map was last told
  uint64_t sequence_ = 0;
};

}  // namespace slict::loop
