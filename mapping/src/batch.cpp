#include "batch.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "morton.hpp"

namespace slict::mapping::detail {

namespace {

constexpr uint64_t kInvalid = ~uint64_t{0};

/// spread3() of every 8-bit value: the Morton code of a voxel inside its coarsest voxel with one table
/// lookup per axis when the map stores at most 9 depths below the coarsest.
constexpr std::array<uint64_t, 256> make_spread8() {
  std::array<uint64_t, 256> t{};
  for (uint64_t v = 0; v < 256; ++v) {
    uint64_t r = 0;
    for (int b = 0; b < 8; ++b) r |= ((v >> b) & 1) << (3 * b);
    t[v] = r;
  }
  return t;
}
constexpr std::array<uint64_t, 256> kSpread8 = make_spread8();
constexpr size_t kPointGrain = 8192;
constexpr size_t kRunGrain = 1024;

template <class F>
void parallel_chunks(size_t n, size_t grain, F&& f) {
  if (n <= grain) {
    f(size_t{0}, n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain),
                    [&](const tbb::blocked_range<size_t>& r) { f(r.begin(), r.end()); });
}

}  // namespace

Status Batch::build(const NodeStore& store, const PointCloud& cloud, const Pose& T_world_cloud) {
  const PlacedCloud one{&cloud, T_world_cloud};
  return build(store, std::span<const PlacedCloud>(&one, 1));
}

Status Batch::build(const NodeStore& store, std::span<const PlacedCloud> clouds) {
  depth_min_ = store.depth_min;
  levels_below_top_ = store.depth_max - store.depth_min;
  cloud_offsets_.clear();
  size_t total = 0;
  for (const PlacedCloud& c : clouds) {
    cloud_offsets_.push_back(total);
    total += c.cloud->size();
  }
  world_.resize(total);
  top_packed_.resize(total);
  local_morton_.resize(total);
  first_out_of_range_ = -1;
  for (size_t k = 0; k < clouds.size(); ++k) {
    transform_and_key(store, *clouds[k].cloud, clouds[k].T_world_cloud, cloud_offsets_[k]);
  }
  SLICT_RETURN_IF_ERROR(check_range(store));
  assign_codes();
  const int bits = 3 * levels_below_top_ + static_cast<int>(std::bit_width(top_keys_.size()));
  radix_sort(keyed_, scratch_, bits);
  levels_.resize(static_cast<size_t>(levels_below_top_ + 1));
  finest_runs(store);
  for (int d = store.depth_min + 1; d <= store.depth_max; ++d) coarser_runs(store, d);
  return ok_status();
}

/// Fills the per-point arrays from `offset` on (build() sized them) and keeps the first point out of range.
void Batch::transform_and_key(const NodeStore& store, const PointCloud& cloud, const Pose& T, size_t offset) {
  const size_t n = cloud.size();
  uint64_t* const top_packed = top_packed_.data() + offset;
  uint64_t* const local_morton = local_morton_.data() + offset;
  Eigen::Vector3d* const world = world_.data() + offset;
  const Eigen::Matrix3d R = T.R();
  const Eigen::Vector3d t = T.p;
  const double inv_edge = 1.0 / store.edge(store.depth_min);
  const double extent = store.extent();
  const int L = levels_below_top_;
  std::atomic<int64_t> first_bad{std::numeric_limits<int64_t>::max()};
  parallel_chunks(n, kPointGrain, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const Point& q = cloud.points[i];
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) {
        top_packed[i] = kInvalid;
        continue;
      }
      const Eigen::Vector3d w = R * q.xyz_d() + t;
      world[i] = w;
      if (!(std::abs(w.x()) <= extent && std::abs(w.y()) <= extent && std::abs(w.z()) <= extent)) {
        top_packed[i] = kInvalid;
        int64_t cur = first_bad.load(std::memory_order_relaxed);
        const auto ii = static_cast<int64_t>(i);
        while (ii < cur && !first_bad.compare_exchange_weak(cur, ii)) {
        }
        continue;
      }
      std::array<int64_t, 3> top{};
      std::array<uint64_t, 3> local{};
      for (int a = 0; a < 3; ++a) {
        const int64_t c = floor_to_int(w[a] * inv_edge);
        top[static_cast<size_t>(a)] = c >> L;
        local[static_cast<size_t>(a)] = static_cast<uint64_t>(c - (top[static_cast<size_t>(a)] << L));
      }
      top_packed[i] = pack_top(top[0], top[1], top[2]);
      local_morton[i] = L <= 8 ? kSpread8[local[0]] | (kSpread8[local[1]] << 1) | (kSpread8[local[2]] << 2)
                                : morton3(local[0], local[1], local[2]);
    }
  });
  const int64_t bad = first_bad.load();
  if (bad != std::numeric_limits<int64_t>::max() && first_out_of_range_ < 0) {
    first_out_of_range_ = static_cast<int64_t>(offset) + bad;
  }
}

Status Batch::check_range(const NodeStore& store) const {
  if (first_out_of_range_ < 0) return ok_status();
  const auto i = static_cast<size_t>(first_out_of_range_);
  const Eigen::Vector3d& w = world_[i];
  // The cloud holding input point i: the last one starting at or before it.
  const auto k = static_cast<size_t>(std::upper_bound(cloud_offsets_.begin(), cloud_offsets_.end(), i) -
                                     cloud_offsets_.begin()) - 1;
  std::ostringstream os;
  if (cloud_offsets_.size() > 1) os << "cloud " << k << " of the batch: ";
  os << "point " << i - cloud_offsets_[k] << " of the cloud lies at (" << w.x() << ", " << w.y() << ", " << w.z()
     << ") m in the map frame, outside the map's range of +-" << store.extent()
     << " m (2^20 voxels of the coarsest depth per axis); the cloud was not inserted";
  return make_error(ErrorCode::kInvalidArgument, os.str());
}

void Batch::assign_codes() {
  top_ids_.clear();
  top_keys_.clear();
  keyed_.clear();
  keyed_.reserve(top_packed_.size());
  const int shift = 3 * levels_below_top_;
  uint64_t last_packed = kInvalid;
  uint64_t last_id = 0;
  for (size_t i = 0; i < top_packed_.size(); ++i) {
    const uint64_t packed = top_packed_[i];
    if (packed == kInvalid) continue;
    if (packed != last_packed) {
      const auto [it, inserted] = top_ids_.try_emplace(packed, static_cast<uint32_t>(top_keys_.size()));
      if (inserted) top_keys_.push_back(unpack_top(packed));
      last_packed = packed;
      last_id = it->second;
    }
    keyed_.push_back({(last_id << shift) | local_morton_[i], static_cast<uint32_t>(i)});
  }
  points_ = keyed_.size();
}

VoxelKey Batch::key_of(int depth, uint64_t code) const {
  const int below = depth_min_ + levels_below_top_ - depth;  // depth_max - depth
  const auto& top = top_keys_[static_cast<size_t>(code >> (3 * below))];
  const uint64_t local = code & ((uint64_t{1} << (3 * below)) - 1);
  return {depth, (top[0] << below) + static_cast<int64_t>(compact3(local)),
          (top[1] << below) + static_cast<int64_t>(compact3(local >> 1)),
          (top[2] << below) + static_cast<int64_t>(compact3(local >> 2))};
}

void Batch::finest_runs(const NodeStore& store) {
  const size_t n = keyed_.size();
  sorted_.resize(n);
  parallel_chunks(n, kPointGrain, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) sorted_[k] = world_[keyed_[k].index];
  });
  run_starts_.clear();
  for (size_t k = 0; k < n; ++k) {
    if (k == 0 || keyed_[k].code != keyed_[k - 1].code) run_starts_.push_back(static_cast<uint32_t>(k));
  }
  run_starts_.push_back(static_cast<uint32_t>(n));
  auto& runs = levels_[0];
  runs.resize(run_starts_.size() - 1);
  const double edge = store.edge(store.depth_min);
  const double inv_edge = 1.0 / edge;
  parallel_chunks(runs.size(), kRunGrain, [&](size_t b, size_t e) {
    for (size_t r = b; r < e; ++r) {
      BatchNode& node = runs[r];
      const uint32_t begin = run_starts_[r], end = run_starts_[r + 1];
      node.code = keyed_[begin].code;
      node.child_begin = begin;
      node.child_end = end;
      // The run's voxel, keyed from its first point exactly as transform_and_key() keyed it.
      const Eigen::Vector3d& w0 = sorted_[begin];
      const Eigen::Vector3d centre((static_cast<double>(floor_to_int(w0.x() * inv_edge)) + 0.5) * edge,
                                   (static_cast<double>(floor_to_int(w0.y() * inv_edge)) + 0.5) * edge,
                                   (static_cast<double>(floor_to_int(w0.z() * inv_edge)) + 0.5) * edge);
      // Two passes over the run relative to the centre: mean, then scatter.
      NodeMoments m{};
      m.n = static_cast<double>(end - begin);
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (uint32_t k = begin; k < end; ++k) sum += sorted_[k] - centre;
      for (int a = 0; a < 3; ++a) m.s[a] = sum[a];
      if (end - begin > 1) {
        const Eigen::Vector3d mu = sum / m.n;
        for (uint32_t k = begin; k < end; ++k) {
          const Eigen::Vector3d q = sorted_[k] - centre - mu;
          m.c[0] += q.x() * q.x();
          m.c[1] += q.x() * q.y();
          m.c[2] += q.x() * q.z();
          m.c[3] += q.y() * q.y();
          m.c[4] += q.y() * q.z();
          m.c[5] += q.z() * q.z();
        }
      }
      node.moments = m;
    }
  });
}

void Batch::coarser_runs(const NodeStore& store, int depth) {
  auto& fine = levels_[static_cast<size_t>(depth - 1 - depth_min_)];
  auto& runs = levels_[static_cast<size_t>(depth - depth_min_)];
  runs.clear();
  for (size_t k = 0; k < fine.size(); ++k) {
    const uint64_t code = fine[k].code >> 3;
    if (runs.empty() || runs.back().code != code) {
      BatchNode& node = runs.emplace_back();
      node.code = code;
      node.child_begin = static_cast<uint32_t>(k);
    }
    runs.back().child_end = static_cast<uint32_t>(k + 1);
    fine[k].parent = static_cast<uint32_t>(runs.size() - 1);
  }
  const double half = 0.5 * store.edge(depth - 1);
  parallel_chunks(runs.size(), kRunGrain, [&](size_t b, size_t e) {
    for (size_t r = b; r < e; ++r) {
      BatchNode& node = runs[r];
      NodeMoments& m = node.moments;
      for (uint32_t k = node.child_begin; k < node.child_end; ++k) {
        // Re-anchor the child at the parent's centre: child centre - parent centre = (bit - 1/2) child edge
        // per axis (exact), S' = S + N (a_child - a_parent); C is unchanged.
        NodeMoments c = fine[k].moments;
        const auto o = static_cast<unsigned>(fine[k].code & 7);
        c.s[0] += c.n * ((o & 1) ? half : -half);
        c.s[1] += c.n * ((o & 2) ? half : -half);
        c.s[2] += c.n * ((o & 4) ? half : -half);
        if (k == node.child_begin) {
          m = c;
        } else {
          merge_packed(m, c);  // eq. (4)
        }
      }
    }
  });
}

}  // namespace slict::mapping::detail
