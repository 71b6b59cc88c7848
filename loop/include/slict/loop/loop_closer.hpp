#pragma once
// The loop closer (METHOD.md step 9): for each new keyframe, find candidates among its K nearest
// keyframes, register it by ICP against a submap around the best ones, accept or reject the loop, and
// when accepted optimise the pose graph.
//
// Frames. The caller gives keyframe poses in one odometry frame `odom` (LoopCorrector: the odometry's frame 0).
// The closer keeps corrected poses in `world`, with T_world_odom (identity until the first accepted loop)
// linking the two: a new keyframe starts at T_world_odom * T_odom_body, its odometry edge is the relative pose
// of consecutive odometry poses, and after a solve T_world_odom maps the newest keyframe's odometry pose onto
// its corrected pose. What an accepted loop changes reaches the odometry and the map as a slict::Correction
// (loop_corrector.hpp).
//
// Several robots (fleet_corrector.hpp). One closer can hold the keyframes of several robots in one pose graph:
// nodes keyed by fleet_key(robot, id), odometry edges along each robot's own chain, each robot with its own
// odometry frame and T_world_odom(robot). The first robot added (the anchor) defines the world (its first node
// is held fixed); another robot joins with join() once its transform into the world is known (relocalisation),
// and its chain is tied to the others by add_relocalization_edge() and by loops. The loop search runs over every
// robot's keyframes: candidates of another robot need no time or path separation (keyframe_database.hpp), and
// pass the same acceptance and pose-graph consistency checks. A solve corrects every robot's chain and frame.
// With one robot (robot 0) the keys are the keyframe ids and everything is as before.
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/loop/cloud_ops.hpp"
#include "slict/loop/icp.hpp"
#include "slict/loop/keyframe_database.hpp"
#include "slict/loop/options.hpp"
#include "slict/loop/points_cache.hpp"
#include "slict/loop/pose_graph.hpp"

namespace slict::loop {

/// Keyframe ids of a robot are below 2^40; a fleet's pose-graph key packs the robot above them (robot 0's key
/// is its keyframe id), as the map server's map_key.
constexpr uint64_t kFleetKeyIdBits = 40;
inline uint64_t fleet_key(uint32_t robot, uint64_t id) { return (uint64_t{robot} << kFleetKeyIdBits) | id; }
inline uint32_t fleet_key_robot(uint64_t key) { return static_cast<uint32_t>(key >> kFleetKeyIdBits); }
inline uint64_t fleet_key_id(uint64_t key) { return key & ((uint64_t{1} << kFleetKeyIdBits) - 1); }

/// One registered candidate and the verdict on it.
struct CandidateCheck {
  LoopCandidate candidate;
  IcpResult icp;
  bool accepted = false;   // passed the acceptance checks
  bool in_graph = false;   // kept as a loop edge (accepted and consistent with the pose graph)
  std::string reason;      // why it was rejected; empty when accepted and kept
  Pose T_candidate_query;  // the measured relative pose of the edge (when in_graph)
};

struct LoopResult {
  uint64_t keyframe_id = 0;
  bool searched = false;          // false when disabled, in the cooldown after a loop, or within
                                  // candidates.search_spacing of the last search
  bool found = false;             // at least one candidate was registered
  bool accepted = false;          // a loop edge was added and the graph re-optimised
  std::string reason;             // the outcome in words (the rejection reason of the nearest candidate)
  std::vector<CandidateCheck> checks;
  std::optional<uint64_t> matched_id;  // the candidate of the accepted loop
  PoseGraphSummary pose_graph;         // of the solve, when one ran
  std::vector<LoopEdgeReport> loop_edges;  // every loop edge after that solve
  double search_seconds = 0;           // candidate search, submaps and ICP
};

class LoopCloser {
 public:
  /// Fails when the options are invalid (naming the key).
  static Result<LoopCloser> create(const LoopOptions& options);

  /// Adds a keyframe (cloud in the body frame, deskewed) of `robot` and runs the loop search on it
  /// (LoopResult::keyframe_id and the candidates' ids are fleet keys). A robot other than the first one
  /// added must have joined. Ids of 2^40 or more are an error.
  Result<LoopResult> add_keyframe(uint64_t id, Time stamp, const Pose& T_odom_body, const PointCloud& cloud_body,
                                  uint32_t robot = 0);
  Result<LoopResult> add_keyframe(uint64_t id, Time stamp, const Pose& T_odom_body, const Points& points_body,
                                  uint32_t robot = 0);
  /// Adds a keyframe without a loop search (the keyframes a robot made before it was relocalised).
  Status insert_keyframe(uint64_t id, Time stamp, const Pose& T_odom_body, const Points& points_body,
                         uint32_t robot = 0);

  /// Gives `robot` (with no keyframe yet) its odometry frame's transform into the world; its keyframes then
  /// enter at T_world_odom * T_odom_body. The first robot added needs none (the identity).
  Status join(uint32_t robot, const Pose& T_world_odom);
  /// A measured relative pose between two nodes of different robots (fleet keys), e.g. the relocalisation of
  /// `to` against the map keyframe `from`: a loop edge (robust loss) that ties a joined robot's chain to the
  /// graph. Unknown keys are an error.
  Status add_relocalization_edge(uint64_t from_key, uint64_t to_key, const Pose& T_from_to, const Matrix6d& information);

  const LoopOptions& options() const { return options_; }
  const KeyframeDatabase& database() const { return database_; }
  const PoseGraph& graph() const { return graph_; }
  /// The current odometry-to-world correction (see the header comment) of the first robot, or of `robot`
  /// (the identity for a robot without keyframes that has not joined).
  const Pose& T_world_odom() const;
  const Pose& T_world_odom(uint32_t robot) const;
  /// Corrected poses of every keyframe, in insertion order (keyed by fleet_key()).
  std::vector<std::pair<uint64_t, Pose>> poses() const;
  /// Corrected poses of `robot`'s keyframes (by keyframe id), in insertion order.
  std::vector<std::pair<uint64_t, Pose>> poses(uint32_t robot) const;
  /// Robots with keyframes here, or joined, in id order.
  std::vector<uint32_t> robots() const;
  bool has_robot(uint32_t robot) const { return chains_.count(robot) != 0; }
  size_t loops_accepted() const { return loops_accepted_; }
  /// Accepted loop edges between keyframes of two robots (counted in loops_accepted() too).
  size_t inter_robot_loops() const { return inter_robot_loops_; }
  /// The body-frame points kept for keyframe `index` (downsampled by submap.keyframe_voxel_size); made again
  /// from the loader when they were dropped (bound_points()).
  Result<std::shared_ptr<const Points>> keyframe_points(size_t index) const { return clouds_.get(index); }
  /// At most `max_in_memory` keyframes' points stay in memory (0: all); the others are dropped and made again
  /// from `loader` (their clouds as first given) when a registration needs them: the same points, the same
  /// results.
  void bound_points(PointsLoader loader, size_t max_in_memory) { clouds_.bound(std::move(loader), max_in_memory); }
  const PointsCache& points() const { return clouds_; }

  /// The registration target around candidate `candidate_index` for the query `query_index`: the
  /// candidate and its neighbours (not within min_path_separation of the query) in the world frame.
  Result<Points> build_submap(size_t candidate_index, size_t query_index) const;

 private:
  /// One robot's chain of keyframes: its frame, its newest odometry pose, its search state.
  struct Chain {
    Pose T_world_odom;
    Pose last_T_odom_body;         // the robot's latest keyframe's odometry pose
    std::vector<size_t> indices;   // database indices, in the robot's order
    size_t cooldown = 0;
    double last_search_path = -1;  // path length of the robot's last searched keyframe (< 0: none yet)
  };

  explicit LoopCloser(const LoopOptions& options) : options_(options), clouds_(options.submap.keyframe_voxel_size) {}
  Status insert(uint32_t robot, uint64_t id, Time stamp, const Pose& T_odom_body, Points points_body);
  CandidateCheck check_candidate(const LoopCandidate& candidate, size_t query_index) const;
  Status close_loops(LoopResult& result);
  /// Adds a loop edge for every check not in `skip` (the rejected and the dropped ones), solves, and returns the solve.
  Result<PoseGraphResult> solve_with(LoopResult& result, const std::vector<bool>& skip);

  LoopOptions options_;
  KeyframeDatabase database_;
  PoseGraph graph_;
  PointsCache clouds_;  // body frame, by database index
  std::vector<size_t> chain_position_;  // by database index: its place in its robot's chain
  std::map<uint32_t, Chain> chains_;
  std::optional<uint32_t> first_robot_;
  size_t loops_accepted_ = 0;
  size_t inter_robot_loops_ = 0;
};

}  // namespace slict::loop
