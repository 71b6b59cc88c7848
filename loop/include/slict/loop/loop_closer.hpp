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
#include <cstddef>
#include <cstdint>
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
#include "slict/loop/pose_graph.hpp"

namespace slict::loop {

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

  /// Adds a keyframe (cloud in the body frame, deskewed) and runs the loop search on it.
  Result<LoopResult> add_keyframe(uint64_t id, Time stamp, const Pose& T_odom_body, const PointCloud& cloud_body);
  Result<LoopResult> add_keyframe(uint64_t id, Time stamp, const Pose& T_odom_body, const Points& points_body);

  const LoopOptions& options() const { return options_; }
  const KeyframeDatabase& database() const { return database_; }
  const PoseGraph& graph() const { return graph_; }
  /// The current odometry-to-world correction (see the header comment).
  const Pose& T_world_odom() const { return T_world_odom_; }
  /// Corrected poses of every keyframe, in insertion order.
  std::vector<std::pair<uint64_t, Pose>> poses() const;
  size_t loops_accepted() const { return loops_accepted_; }
  /// The body-frame points kept for keyframe `index` (downsampled by submap.keyframe_voxel_size).
  const Points& keyframe_points(size_t index) const { return clouds_[index]; }

  /// The registration target around candidate `candidate_index` for the query `query_index`: the
  /// candidate and its neighbours (not within min_path_separation of the query) in the world frame.
  Points build_submap(size_t candidate_index, size_t query_index) const;

 private:
  explicit LoopCloser(const LoopOptions& options) : options_(options) {}
  Status insert(uint64_t id, Time stamp, const Pose& T_odom_body, Points points_body);
  CandidateCheck check_candidate(const LoopCandidate& candidate, size_t query_index) const;
  Status close_loops(LoopResult& result);
  /// Adds a loop edge for every check not in `skip` (the rejected and the dropped ones), solves, and returns the solve.
  Result<PoseGraphResult> solve_with(LoopResult& result, const std::vector<bool>& skip);

  LoopOptions options_;
  KeyframeDatabase database_;
  PoseGraph graph_;
  std::vector<Points> clouds_;  // body frame, by database index
  Pose T_world_odom_;
  Pose last_T_odom_body_;       // the latest keyframe's odometry pose
  size_t cooldown_ = 0;
  double last_search_path_ = -1;  // path length of the last searched keyframe (< 0: none yet)
  size_t loops_accepted_ = 0;
};

}  // namespace slict::loop
