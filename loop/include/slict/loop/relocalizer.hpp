#pragma once
// Relocalisation in a saved map: a robot that starts anywhere inside the mapped area, with no prior pose, finds
// its pose in the map frame from one keyframe; a start outside the map fails with a reason (a wrong lock is the
// worst outcome).
//
// The search, over x, y, z and yaw (gravity is known: roll and pitch come from the query's T_world_body):
//   1. Place descriptors (place_descriptor.hpp) of every map keyframe, made once when it is added, from its cloud
//      levelled by its own pose's roll and pitch; the query's from its cloud levelled by its roll and pitch.
//   2. The ring key keeps options.ring_key_candidates keyframes, the full descriptor comparison over every yaw
//      shift ranks them; up to options.max_candidates within options.max_descriptor_distance are tried.
//   3. For each, options.yaw_seeds seeds (its best descriptor yaws) start a point-to-plane ICP (icp.hpp) of the
//      query against the candidate's submap (its nearest map keyframes, merged and downsampled). Seed:
//      T_map_body = (Rz(yaw_kf + yaw_descriptor) R_tilt_query, p_kf).
//   4. A registration is a hypothesis when it passes the loop closer's acceptance checks (acceptance.hpp:
//      converged, fitness, inlier ratio, translation observability, and the bounds on how far ICP moved from
//      its seed).
//   5. The best hypothesis (highest inlier ratio) is accepted when it is unique (it beats the best hypothesis
//      distinct from it, by options.uniqueness_margin of inlier ratio) and consistent: the registrations of at
//      least options.min_support candidate keyframes reach it, its gravity direction (ICP is free in roll and
//      pitch) agrees with the query's within options.max_tilt_change_deg, and it lies within
//      options.max_keyframe_distance of a map keyframe.
//
// Covariance (of T_map_body), from the final ICP's normal equations: information = H / sigma^2 with
// H = sum_i w_i J_i^T J_i over the inliers (point-to-plane rows, icp.cpp) and sigma = max(rmse,
// options.icp.residual_sigma_floor); covariance = information^-1. Tangent order and convention are those of
// icp.hpp: T_map_body (+) [phi; rho] = (R Exp(phi), t + R rho), rotation first (rad), then translation (m),
// both in the body frame. It treats the source points' residuals as independent, and says nothing of a wrong
// lock: it is the spread of a correct one.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/loop/cloud_ops.hpp"
#include "slict/loop/icp.hpp"
#include "slict/loop/keyframe_database.hpp"
#include "slict/loop/options.hpp"
#include "slict/loop/place_descriptor.hpp"
#include "slict/loop/points_cache.hpp"

namespace slict::loop {

/// One registration of the query (a candidate keyframe and a yaw seed) and the verdict on it.
struct RelocalizationHypothesis {
  uint32_t robot_id = 0;          // of the candidate keyframe
  uint64_t keyframe_id = 0;
  double descriptor_distance = 1;
  double seed_yaw = 0;            // rad, the descriptor's yaw of the query in the keyframe's levelled frame
  Pose T_map_body_seed;
  IcpResult icp;
  std::string rejection;          // empty when it passed the acceptance checks
};

struct RelocalizationResult {
  bool success = false;
  Pose T_map_body;                                          // the query's body pose in the map frame (when success)
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  // of T_map_body (header)
  double inlier_ratio = 0, rmse = 0;                        // of the final ICP (the best hypothesis)
  size_t candidates = 0;                                    // hypotheses tried (registrations)
  std::string reason;                                       // why it failed, or what it matched
  // Diagnostics.
  std::optional<std::pair<uint32_t, uint64_t>> matched;     // (robot id, keyframe id) of the best hypothesis
  size_t support = 0;                                       // candidate keyframes agreeing with the best
  double second_inlier_ratio = 0;                           // of the best distinct hypothesis (0: none)
  std::vector<RelocalizationHypothesis> hypotheses;         // every registration, in the order tried
};

class Relocalizer {
 public:
  /// Fails when the options are invalid (naming the key).
  static Result<Relocalizer> create(const RelocalizationOptions& options);

  /// The map to search: keyframes with their body-frame clouds and their poses in the map frame
  /// (keyframe.T_world_body is read as T_map_body). (robot_id, id) pairs are unique. A keyframe without a
  /// cloud, with no finite point or with a non-finite pose is an error and changes nothing.
  Status add_map_keyframe(const Keyframe& keyframe);
  /// A map keyframe's new pose (after a loop correction); its descriptor is made again (its roll and pitch
  /// level the cloud). An unknown keyframe or a non-finite pose is an error.
  Status set_map_keyframe_pose(uint32_t robot_id, uint64_t keyframe_id, const Pose& T_map_body);
  /// The same for many keyframes at once (one rebuild of the position index); all or nothing.
  Status set_map_keyframe_poses(uint32_t robot_id, const std::vector<std::pair<uint64_t, Pose>>& poses);

  /// Global search with no prior position: the query's T_world_body is used only for its gravity direction
  /// (roll, pitch), as the odometry gives it in its own frame. Deterministic for the same inputs. A failed
  /// search is success == false with a reason; errors are for bad input (no cloud, no finite point,
  /// a non-finite pose). It reads the map only (its registration targets are its own), so several
  /// relocalize() calls may run at once, but not alongside add_map_keyframe or set_map_keyframe_pose(s).
  /// Cost: about 2 CPU s on a 150-keyframe map (BENCHMARK.md "Relocalisation").
  Result<RelocalizationResult> relocalize(const Keyframe& query) const;

  /// At most `max_in_memory` map keyframes' points stay in memory (0: all); the others are made again from
  /// `loader` (keys: fleet_key(robot_id, id)) when a search or a new pose needs them. Same points, same results.
  void bound_points(PointsLoader loader, size_t max_in_memory) { points_.bound(std::move(loader), max_in_memory); }
  const PointsCache& points() const { return points_; }

  size_t size() const { return keyframes_.size(); }
  const RelocalizationOptions& options() const { return options_; }

 private:
  struct MapKeyframe {
    uint32_t robot_id = 0;
    uint64_t id = 0;
    PlaceDescriptor descriptor;  // of its points (points_) levelled by the pose's roll and pitch
  };
  struct Candidate {
    size_t index = 0;
    std::vector<DescriptorMatch> alignments;
  };

  explicit Relocalizer(const RelocalizationOptions& options);
  PlaceDescriptorParams descriptor_params() const;
  PlaceDescriptor describe_level(const Points& points_body, const Eigen::Quaterniond& q_world_body) const;
  std::vector<Candidate> rank_candidates(const PlaceDescriptor& query) const;
  Result<Points> build_submap(size_t index) const;
  /// The verdict over result.hypotheses (step 5 of the header); query_q is the query's T_world_body rotation.
  void decide(const Eigen::Quaterniond& query_q, RelocalizationResult& result) const;
  const Pose& pose_of(size_t index) const { return database_.at(index).T_world_body; }

  RelocalizationOptions options_;
  std::vector<MapKeyframe> keyframes_;
  PointsCache points_;         // body frame, downsampled by options.keyframe_voxel_size; by index into keyframes_
  KeyframeDatabase database_;  // poses and the position index; its ids are indices into keyframes_
  std::unordered_map<uint32_t, std::unordered_map<uint64_t, size_t>> index_of_;  // robot -> keyframe id -> index
};

}  // namespace slict::loop
