#include "query.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <optional>

namespace slict::mapping::detail {

namespace {

/// The node caches are mutable (Level::cache() returns them from const levels); so is their tag.
uint32_t load_tag(NodeCache& c) { return std::atomic_ref<uint32_t>(c.tag).load(std::memory_order_acquire); }

}  // namespace

CachedSurfel cached_surfel(const Level& level, uint32_t slot) {
  NodeCache& cache = level.cache(slot);
  std::atomic_ref<uint32_t> tag(cache.tag);
  uint32_t t = tag.load(std::memory_order_acquire);
  if ((t & 0xff) == kValid) {
    return {Eigen::Vector3f(cache.mean[0], cache.mean[1], cache.mean[2]),
            Eigen::Vector3f(cache.normal[0], cache.normal[1], cache.normal[2]), cache.planarity};
  }
  const Surfel s = surfel_from_moments(level.moments(slot).to_moments(), Eigen::Vector3d::Zero(), level.depth);
  const CachedSurfel v{s.mean.cast<float>(), s.normal.cast<float>(), static_cast<float>(s.planarity)};
  // Publish only when the node is still stale and nobody else is computing it; readers never see the
  // fields before the release store of kValid.
  if ((t & 0xff) == kStale &&
      tag.compare_exchange_strong(t, (t & ~0xffu) | kComputing, std::memory_order_acquire)) {
    for (int a = 0; a < 3; ++a) {
      cache.mean[a] = v.mean[a];
      cache.normal[a] = v.normal[a];
    }
    cache.planarity = v.planarity;
    tag.store((t & ~0xffu) | kValid, std::memory_order_release);
  }
  return v;
}

namespace {

constexpr int kMaxDepth = 15;  // SurfelMapOptions::validate bounds depth_max below this

struct Candidate {
  VoxelKey key;
  uint32_t slot = kNoNode;
  CachedSurfel surfel;
  double distance = 0;
};

struct Visit {
  VoxelKey key;
  uint32_t slot = kNoNode;
};

/// The per-point query: stage (a) minus the cube test (done by the caller), stage (b), and the keep rule.
class PointQuery {
 public:
  /// `deferred`: kFinest's nodes wait there for finish() (cleared here); null: every node is evaluated at once.
  PointQuery(const NodeStore& store, const Eigen::Vector3d& f, double range, const AssociationOptions& o,
             std::vector<SurfelMatch>& out, std::vector<Visit>* deferred)
      : store_(store), f_(f), range_(range), o_(o), r2_(o.radius * o.radius), out_(out),
        deferred_(o.keep == AssociationKeep::kAll ? nullptr : deferred) {
    if (deferred_) deferred_->clear();
  }

  double r2() const { return r2_; }
  const Eigen::Vector3d& point() const { return f_; }

  /// A node whose cube meets the sphere: evaluated at once, or when finish() reaches its depth (deferred).
  void visit(const VoxelKey& key, uint32_t slot) {
    if (key.depth < o_.depth_min || key.depth > o_.depth_max) return;
    if (deferred_) {
      deferred_->push_back(Visit{key, slot});
    } else {
      evaluate(key, slot);
    }
  }

  /// kFinest: appends the finest depth whose nearest surfel scores above min_score (kAll appends as it goes).
  /// Deferred, the depths are evaluated finest first and the coarser ones only while none has matched: the
  /// nearest surfel of a depth, the least (|d|, key), does not depend on the order its nodes are evaluated
  /// in, so the result is that of evaluating every node (associate_all_nodes does, as the reference).
  void finish() {
    if (o_.keep == AssociationKeep::kAll) return;
    for (int d = std::max(o_.depth_min, 0); d <= std::min(o_.depth_max, store_.depth_max); ++d) {
      if (deferred_) {
        for (const Visit& v : *deferred_) {
          if (v.key.depth == d) evaluate(v.key, v.slot);
        }
      }
      const auto& best = best_[static_cast<size_t>(d)];
      if (!best) continue;
      SurfelMatch m = to_match(*best);
      if (m.score > o_.min_score) {
        out_.push_back(m);
        return;
      }
    }
  }

 private:
  /// Stage (a) predicates on N and rho, then stage (b).
  void evaluate(const VoxelKey& key, uint32_t slot) {
    const Level& level = store_.level(key.depth);
    if ((load_tag(level.cache(slot)) >> 8) < static_cast<uint32_t>(o_.min_points)) return;
    const CachedSurfel s = cached_surfel(level, slot);
    if (!(static_cast<double>(s.planarity) > o_.planarity_threshold(key.depth))) return;
    const Eigen::Vector3d f_local = f_ - voxel_centre(key, store_.leaf_size);
    const double d = s.normal.cast<double>().dot(f_local - s.mean.cast<double>());
    if (!(std::abs(d) < o_.max_distance)) return;
    if (o_.keep == AssociationKeep::kAll) {
      out_.push_back(to_match(Candidate{key, slot, s, d}));
      return;
    }
    auto& best = best_[static_cast<size_t>(key.depth)];
    if (!best || std::abs(d) < std::abs(best->distance) ||
        (std::abs(d) == std::abs(best->distance) && less(key, best->key))) {
      best = Candidate{key, slot, s, d};
    }
  }

  static bool less(const VoxelKey& a, const VoxelKey& b) {
    return a.x != b.x ? a.x < b.x : (a.y != b.y ? a.y < b.y : a.z < b.z);
  }

  SurfelMatch to_match(const Candidate& c) const {
    SurfelMatch m;
    m.voxel = c.key;
    m.count = static_cast<uint64_t>(store_.level(c.key.depth).moments(c.slot).n);
    m.planarity = static_cast<double>(c.surfel.planarity);
    m.mean = voxel_centre(c.key, store_.leaf_size) + c.surfel.mean.cast<double>();
    m.normal = c.surfel.normal.cast<double>();
    m.distance = c.distance;
    const double weight = range_ > 0 ? 1.0 - 0.9 * std::abs(c.distance) / range_ : 1.0;
    m.score = weight * m.planarity;  // reference code's score (METHOD.md step 4)
    return m;
  }

  const NodeStore& store_;
  Eigen::Vector3d f_;
  double range_;
  const AssociationOptions& o_;
  double r2_;
  std::vector<SurfelMatch>& out_;
  std::vector<Visit>* deferred_;
  std::array<std::optional<Candidate>, kMaxDepth + 1> best_;
};

/// Visits the node, then every existing child whose cube meets the sphere.
void descend(const NodeStore& store, PointQuery& q, int lowest, const VoxelKey& key, uint32_t slot) {
  q.visit(key, slot);
  const int child_depth = key.depth - 1;
  if (child_depth < lowest) return;
  const NodeLinks& links = store.level(key.depth).links(slot);
  const double e = store.edge(child_depth);
  const Eigen::Vector3d& p = q.point();
  const std::array<int64_t, 3> k{key.x, key.y, key.z};
  double g2[3][2];
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 2; ++b) {
      const int64_t kc = 2 * k[static_cast<size_t>(a)] + b;
      const double g = axis_gap(static_cast<double>(kc) * e, static_cast<double>(kc + 1) * e, p[a]);
      g2[a][b] = g * g;
    }
  }
  // Children meeting the sphere; their cache lines are prefetched together so that the misses overlap.
  const Level& finer = store.level(child_depth);
  unsigned hit[8];
  unsigned hits = 0;
  for (unsigned o = 0; o < 8; ++o) {
    const uint32_t c = links.child[o];
    if (c == kNoNode) continue;
    const double d2 = g2[0][o & 1] + g2[1][(o >> 1) & 1] + g2[2][(o >> 2) & 1];
    if (d2 <= q.r2()) {
      __builtin_prefetch(&finer.cache(c));
      hit[hits++] = o;
    }
  }
  for (unsigned h = 0; h < hits; ++h) descend(store, q, lowest, child_key(key, hit[h]), links.child[hit[h]]);
}

/// Coarsest-depth voxel coordinates whose slab along one axis is within r of p.
std::pair<int64_t, int64_t> axis_candidates(double p, double r, double e) {
  const int64_t k0 = floor_to_int(p / e);
  int64_t lo = k0, hi = k0;
  while (axis_gap(static_cast<double>(lo - 1) * e, static_cast<double>(lo) * e, p) <= r) --lo;
  while (axis_gap(static_cast<double>(hi + 1) * e, static_cast<double>(hi + 2) * e, p) <= r) ++hi;
  return {lo, hi};
}

}  // namespace

void associate_tree(const NodeStore& store, const Eigen::Vector3d& f, double range, const AssociationOptions& o,
                    std::vector<SurfelMatch>& out) {
  if (!f.allFinite() || store.top.empty()) return;
  const double e = store.edge(store.depth_max);
  if (!(f.cwiseAbs().maxCoeff() <= store.extent() + e)) return;
  thread_local std::vector<Visit> deferred;
  PointQuery q(store, f, range, o, out, &deferred);
  const int lowest = std::max(o.depth_min, store.depth_min);
  const auto [x0, x1] = axis_candidates(f.x(), o.radius, e);
  const auto [y0, y1] = axis_candidates(f.y(), o.radius, e);
  const auto [z0, z1] = axis_candidates(f.z(), o.radius, e);
  for (int64_t x = x0; x <= x1; ++x) {
    for (int64_t y = y0; y <= y1; ++y) {
      for (int64_t z = z0; z <= z1; ++z) {
        const VoxelKey key{store.depth_max, x, y, z};
        if (std::abs(x) >= kTopCoordLimit || std::abs(y) >= kTopCoordLimit || std::abs(z) >= kTopCoordLimit) continue;
        if (cube_distance2(voxel_lower(key, store.leaf_size), voxel_upper(key, store.leaf_size), f) > q.r2()) continue;
        const auto it = store.top.find(pack_top(x, y, z));
        if (it != store.top.end()) descend(store, q, lowest, key, it->second);
      }
    }
  }
  q.finish();
}

void associate_all_nodes(const NodeStore& store, const Eigen::Vector3d& f, double range, const AssociationOptions& o,
                         std::vector<SurfelMatch>& out) {
  if (!f.allFinite()) return;
  PointQuery q(store, f, range, o, out, nullptr);
  visit_nodes(store, [&](const VoxelKey& key, uint32_t slot) {
    if (cube_distance2(voxel_lower(key, store.leaf_size), voxel_upper(key, store.leaf_size), f) <= q.r2()) {
      q.visit(key, slot);
    }
  });
  q.finish();
}

}  // namespace slict::mapping::detail
