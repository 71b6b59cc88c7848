#pragma once
// Keyframe positions in an incrementally grown k-d tree (nanoflann's dynamic index: a logarithmic set
// of static trees, so an insertion costs amortised O(log^2 n)), with the loop-candidate rule of
// METHOD.md step 9: among the K nearest keyframes of a new one, those far enough in time and in path
// length travelled (and close enough in space).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/loop/options.hpp"

namespace slict::loop {

struct KeyframeEntry {
  uint64_t id = 0;
  Time stamp;
  Pose T_world_body;
  double path_length = 0;  // m travelled from the robot's first keyframe (sum of its consecutive position steps)
  uint32_t robot = 0;      // whose keyframe it is (one database may hold the keyframes of several robots)
};

struct LoopCandidate {
  size_t index = 0;         // into the database (insertion order)
  uint64_t id = 0;
  double distance = 0;      // m between the positions
  Duration time_separation; // |t_query - t_candidate|
  double path_separation = 0;  // m travelled between the two; for keyframes of two robots, the sum of both
                               // robots' paths from their first keyframes (what both odometries drifted over)
  bool other_robot = false;    // the candidate is another robot's keyframe
};

class KeyframeDatabase {
 public:
  KeyframeDatabase();
  KeyframeDatabase(KeyframeDatabase&&) noexcept;
  KeyframeDatabase& operator=(KeyframeDatabase&&) noexcept;
  ~KeyframeDatabase();

  /// Appends a keyframe of `robot`. Ids are unique over all robots; the path length grows by the step from
  /// that robot's previous keyframe.
  Status add(uint64_t id, Time stamp, const Pose& T_world_body, uint32_t robot = 0);

  size_t size() const { return entries_.size(); }
  const KeyframeEntry& at(size_t index) const { return entries_[index]; }
  const std::vector<KeyframeEntry>& entries() const { return entries_; }
  std::optional<size_t> index_of(uint64_t id) const;

  /// Indices of the k keyframes nearest to p_world, nearest first (ties by index).
  std::vector<size_t> k_nearest(const Eigen::Vector3d& p_world, size_t k) const;

  /// Loop candidates of the keyframe at query_index, nearest first: among its options.k_nearest
  /// nearest other keyframes, those within options.max_distance and, when of the same robot, at least
  /// min_time_separation and min_path_separation away from it (another robot's keyframe is never the
  /// query's own recent past, so neither separation applies to it).
  std::vector<LoopCandidate> candidates(size_t query_index, const CandidateOptions& options) const;

  /// Replaces poses (after a pose-graph correction) and rebuilds the tree. Unknown ids are an error
  /// and leave the database unchanged. Path lengths stay those of the odometry.
  Status update_poses(const std::vector<std::pair<uint64_t, Pose>>& poses);

 private:
  struct Tree;
  void rebuild_tree();
  void clear();

  std::vector<KeyframeEntry> entries_;
  std::vector<Eigen::Vector3d> positions_;  // what the tree indexes
  std::unordered_map<uint64_t, size_t> index_of_id_;
  std::unordered_map<uint32_t, size_t> last_of_robot_;  // robot -> index of its newest keyframe
  std::unique_ptr<Tree> tree_;
};

}  // namespace slict::loop
