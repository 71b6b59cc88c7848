#pragma once
// The multi-scale surfel map (METHOD.md "Surfels"; paper Sec. II-C, eq. 3-5) and the two-stage
// point-to-surfel association (METHOD.md step 4; paper Sec. III-D).
//
// Design (why it is fast; the details are in src/node_store.hpp and src/batch.hpp):
// - A pointer-free octree: one node pool per depth (chunked arrays, no reallocation copies), each node
//   holding its moments (N, S, C of eq. 3) relative to its voxel centre, a 32-byte query cache
//   (mean, normal, planarity as float, plus N) and, above the finest stored depth, 8 child indices.
//   Only the coarsest depth is hashed (tsl::robin_map keyed by the packed voxel coordinates); every
//   other node is reached through its parent. Leaves (depth 0) are never associated, so by default they
//   are not stored (SurfelMapOptions::keep_leaves).
// - Insertion is batched per keyframe: the points are transformed, keyed by Morton code inside their
//   coarsest voxel and radix-sorted, so each voxel of every depth is one contiguous run. The moments of a
//   run are computed once (two-pass at the finest depth, then eq. 4 upwards) and merged into the map
//   node with eq. (4) -- or taken out with eq. (5) when a keyframe is removed or moved. The tree is
//   updated per touched voxel, never per point and per depth, and nothing is ever rebuilt.
// - The query descends from the coarsest voxels that meet the sphere and only visits children whose
//   cube meets it, so its cost does not grow with the map. Planarity, normal and mean are computed on
//   demand from the moments and cached until the node changes (lock-free; concurrent queries are safe).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/mapping/map_snapshot.hpp"
#include "slict/mapping/surfel_map_options.hpp"
#include "slict/mapping/surfel_math.hpp"
#include "slict/mapping/voxel.hpp"

namespace slict::mapping {

/// One node as seen from outside (exports, statistics, tests).
struct NodeView {
  VoxelKey key;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // the anchor of `moments`, world frame, m
  Moments moments;                                   // S relative to `centre`
  /// The surfel computed in double precision from the moments.
  Surfel surfel() const { return surfel_from_moments(moments, centre, key.depth); }
};

/// One accepted point-to-surfel association.
struct SurfelMatch {
  VoxelKey voxel;                                    // the node (its depth is the scale)
  uint64_t count = 0;                                // N
  double planarity = 0;                              // rho
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();    // mu, world frame, m
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); // n, unit
  double distance = 0;                               // n^T (f - mu), signed, m
  double score = 0;                                  // (1 - 0.9 |distance| / range) rho; rho when range <= 0
};

/// Results of a batch query: point i's matches are matches[offsets[i], offsets[i + 1]).
struct AssociationBatch {
  std::vector<uint32_t> offsets;
  std::vector<SurfelMatch> matches;
  /// Buffers of associate_batch, kept so that a reused batch allocates nothing: not results.
  std::vector<std::vector<SurfelMatch>> block_scratch;
  std::vector<uint64_t> order_scratch;
  std::vector<uint32_t> where_scratch;

  size_t points() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  std::span<const SurfelMatch> of(size_t i) const {
    return {matches.data() + offsets[i], matches.data() + offsets[i + 1]};
  }
  /// Points with at least one match.
  size_t associated_points() const;
};

struct LevelStats {
  int depth = 0;
  size_t nodes = 0;
  size_t planar = 0;  // nodes passing N >= min_points and rho > rho_min(depth) of the map's association options
};

struct MapStats {
  uint64_t points = 0;            // points held by the map (finite points of all keyframes)
  size_t keyframes = 0;
  std::vector<LevelStats> levels; // finest stored depth first
  size_t node_bytes = 0;          // node pools, free lists and the coarsest-depth hash table
  size_t keyframe_bytes = 0;      // keyframe clouds (shared with whoever else holds them)
};

class SurfelMap {
 public:
  /// Validates the options (errors name the key).
  static Result<SurfelMap> create(const SurfelMapOptions& options);
  SurfelMap(SurfelMap&&) noexcept;
  SurfelMap& operator=(SurfelMap&&) noexcept;
  ~SurfelMap();

  const SurfelMapOptions& options() const;

  // --- Keyframe bookkeeping (how odometry keyframes and loop-closure corrections reach the map) ---
  /// Adds the keyframe's cloud (body frame) at T_world_body. Non-finite points are skipped. Fails,
  /// leaving the map unchanged, when the id exists, the cloud is null, or a point lies outside the
  /// map's range (+-2^20 coarsest voxels per axis).
  Status insert_keyframe(const Keyframe& keyframe);
  /// Re-maps a keyframe: subtracts its points at the old pose (eq. 5), adds them at the new one (eq. 4).
  Status move_keyframe(uint64_t id, const Pose& T_world_body);
  /// Re-maps several keyframes at once (a loop correction): the points of all of them are subtracted at
  /// their old poses in one batch and added at the new ones in another, so a voxel that several of them
  /// share is updated twice instead of twice per keyframe. The map equals that of one move_keyframe()
  /// per keyframe up to rounding. All or nothing: an unknown or repeated id, or a new pose that puts a
  /// point out of range, fails and leaves the map unchanged.
  Status move_keyframes(std::span<const std::pair<uint64_t, Pose>> moves);
  /// Subtracts the keyframe's points (eq. 5); nodes left empty are removed.
  Status remove_keyframe(uint64_t id);
  const Keyframe* find_keyframe(uint64_t id) const;
  std::vector<uint64_t> keyframe_ids() const;  // ascending
  /// Drops a keyframe's cloud from memory, for an owner that keeps the clouds elsewhere (the map server's
  /// keyframe store): its pose and its points in the nodes stay, find_keyframe() then has a null cloud_body.
  /// Moving or removing it, snapshot() and save_map() need the cloud back first (attach_cloud()); without it
  /// they fail naming the keyframe (snapshot() leaves the cloud null).
  Status release_cloud(uint64_t id);
  /// Gives a released keyframe its cloud back: it must have the point count of the cloud it was inserted with.
  Status attach_cloud(uint64_t id, std::shared_ptr<const PointCloud> cloud);
  /// Keyframes whose cloud is in memory (not released).
  size_t clouds_in_memory() const;

  // --- Association (METHOD.md step 4). Const: safe from many threads, not during an update. ---
  /// Matches of point f_world (world frame); `range` is |f_body| for the score (<= 0: unknown).
  /// Appends to `out` (which is not cleared).
  void associate(const Eigen::Vector3d& f_world, double range, const AssociationOptions& options,
                 std::vector<SurfelMatch>& out) const;
  /// With the map's own association options.
  void associate(const Eigen::Vector3d& f_world, double range, std::vector<SurfelMatch>& out) const;
  /// Every point of a batch, in parallel (TBB), visited in Morton order of their position (neighbouring
  /// points reuse the same nodes while they are in cache); results in the input order. `range` is empty
  /// (unknown) or one per point.
  void associate_batch(std::span<const Eigen::Vector3d> f_world, std::span<const double> range,
                       const AssociationOptions& options, AssociationBatch& out) const;
  /// The same answer as associate(), found by testing every node of the map: the brute-force reference.
  void associate_exhaustive(const Eigen::Vector3d& f_world, double range, const AssociationOptions& options,
                            std::vector<SurfelMatch>& out) const;

  // --- Inspection ---
  /// Visits every node, depth-first from the coarsest depth.
  void for_each_node(const std::function<void(const NodeView&)>& visit) const;
  /// Visits the nodes at depths >= finest_depth whose voxel cube meets the closed box [lo, hi], skipping
  /// every subtree whose cube misses it (the octree's own traversal; a node's surfel mean lies in its cube).
  /// Order: depth-first from the coarsest depth, top voxels in no particular order.
  void for_each_node_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int finest_depth,
                            const std::function<void(const NodeView&)>& visit) const;
  std::optional<NodeView> find_node(const VoxelKey& key) const;
  /// The voxel holding p_world at `depth`.
  VoxelKey voxel_of(const Eigen::Vector3d& p_world, int depth) const;
  MapStats stats() const;
  /// Computes every stale surfel cache now, in parallel (queries otherwise do it lazily on first use).
  void refresh_surfels() const;

  // --- Persistence (the file format lives in slict_mapping_io) ---
  /// Every node's moments and every keyframe.
  MapSnapshot snapshot() const;
  /// Rebuilds a map exactly as snapshotted. Checks the snapshot's consistency (structure, keys in range,
  /// no duplicates, every parent present, each parent's N equal to the sum of its children's, the point
  /// total equal to the keyframes' points) and names what is wrong.
  static Result<SurfelMap> from_snapshot(const MapSnapshot& snapshot, const AssociationOptions& association = {});

 private:
  struct Impl;
  explicit SurfelMap(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slict::mapping
