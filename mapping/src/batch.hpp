#pragma once
// One keyframe's points grouped into the voxels of every stored depth (internal).
//
// Each point gets a code = (id of its coarsest voxel within the batch) << 3L | Morton code of its
// finest voxel inside that coarsest voxel, L = depth_max - depth_min. After a radix sort, the points of
// any voxel at any depth d form one contiguous run (codes sharing the prefix code >> 3(d - depth_min)),
// so the batch's moments are computed once per voxel: in two passes at the finest depth, then by eq. (4)
// from the children upwards. Applying the batch to the map then touches each voxel once.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <tsl/robin_map.h>

#include "node_store.hpp"
#include "radix_sort.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/mapping/surfel_math.hpp"

namespace slict::mapping::detail {

struct BatchNode {
  uint64_t code = 0;         // top id << 3(depth_max - d) | Morton code of the voxel inside its top voxel
  uint32_t child_begin = 0;  // children: [child_begin, child_end) of the next finer depth's runs
  uint32_t child_end = 0;
  uint32_t parent = 0;       // index of the run containing this one at the next coarser depth
  NodeMoments moments{};     // relative to the voxel centre
};

/// One cloud of a batch and where it is placed.
struct PlacedCloud {
  const PointCloud* cloud = nullptr;
  Pose T_world_cloud;
};

class Batch {
 public:
  /// Groups the finite points of `cloud` placed at T_world_cloud. Fails, naming the point, when a point
  /// is outside the map's range. Reuses its buffers between calls.
  Status build(const NodeStore& store, const PointCloud& cloud, const Pose& T_world_cloud);
  /// The same for the points of several clouds together (each voxel is touched once for all of them).
  /// Fails, naming the cloud (its index in `clouds`) and the point, when a point is outside the range.
  Status build(const NodeStore& store, std::span<const PlacedCloud> clouds);

  /// Runs at `depth`, ordered by code.
  const std::vector<BatchNode>& runs(int depth) const { return levels_[static_cast<size_t>(depth - depth_min_)]; }
  /// The voxel of a run at `depth`.
  VoxelKey key_of(int depth, uint64_t code) const;
  /// Finite points grouped (non-finite ones are skipped).
  uint64_t points() const { return points_; }
  /// Scratch for apply_*: the node slot of each run at `depth`.
  std::vector<uint32_t>& slots(int depth) {
    const auto i = static_cast<size_t>(depth - depth_min_);
    if (slots_.size() <= i) slots_.resize(i + 1);
    return slots_[i];
  }

 private:
  void transform_and_key(const NodeStore& store, const PointCloud& cloud, const Pose& T, size_t offset);
  Status check_range(const NodeStore& store) const;
  void assign_codes();
  void finest_runs(const NodeStore& store);
  void coarser_runs(const NodeStore& store, int depth);

  int depth_min_ = 0;
  int levels_below_top_ = 0;  // L
  uint64_t points_ = 0;
  std::vector<Eigen::Vector3d> world_;      // per input point
  std::vector<uint64_t> top_packed_;        // per input point; kInvalid for skipped points
  std::vector<uint64_t> local_morton_;      // per input point
  std::vector<CodeIndex> keyed_, scratch_;
  std::vector<Eigen::Vector3d> sorted_;     // world points in code order
  std::vector<uint32_t> run_starts_;        // finest runs: start offsets into sorted_ (plus the end)
  std::vector<std::array<int64_t, 3>> top_keys_;  // per top id
  tsl::robin_map<uint64_t, uint32_t, TopKeyHash> top_ids_;
  std::vector<std::vector<BatchNode>> levels_;
  std::vector<std::vector<uint32_t>> slots_;
  std::vector<size_t> cloud_offsets_;       // first input point of each cloud of the last build
  int64_t first_out_of_range_ = -1;
};

}  // namespace slict::mapping::detail
