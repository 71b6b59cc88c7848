#include "slict/mapping/map_query.hpp"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <sstream>
#include <string>
#include <tuple>

namespace slict::mapping {

namespace {

const char* kAxis[3] = {"x", "y", "z"};

std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

Status invalid(const std::string& what) { return make_error(ErrorCode::kInvalidArgument, what); }

bool key_less(const VoxelKey& a, const VoxelKey& b) {
  return std::tie(a.depth, a.x, a.y, a.z) < std::tie(b.depth, b.x, b.y, b.z);
}

/// The nodes the query keeps among those `walk` visits; *matched counts them. Past `cap` they are only
/// counted: a query too large to answer costs no eigen decomposition.
template <class Walk>
std::vector<QueriedSurfel> collect(const SurfelQuery& q, size_t cap, size_t* matched, Walk&& walk) {
  std::vector<QueriedSurfel> out;
  *matched = 0;
  const double min_points = std::max<double>(1.0, static_cast<double>(q.min_points));
  walk([&](const NodeView& v) {
    if (q.depth >= 0 && v.key.depth != q.depth) return;
    if (v.moments.n < min_points) return;
    // The mean as the surfel computes it, without the eigen decomposition of nodes outside the region.
    const Eigen::Vector3d mean = v.centre + v.moments.mean();
    if (!q.region.contains(mean)) return;
    if (++*matched <= cap) out.push_back(QueriedSurfel{v.key, v.surfel()});
  });
  sort_surfels(out);
  return out;
}

}  // namespace

QueryRegion QueryRegion::box(const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  QueryRegion r;
  r.shape = Shape::kBox;
  r.min = min;
  r.max = max;
  return r;
}

QueryRegion QueryRegion::sphere(const Eigen::Vector3d& centre, double radius) {
  QueryRegion r;
  r.shape = Shape::kSphere;
  r.centre = centre;
  r.radius = radius;
  return r;
}

bool QueryRegion::contains(const Eigen::Vector3d& p) const {
  if (shape == Shape::kBox) return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  return (p - centre).squaredNorm() <= radius * radius;
}

Eigen::Vector3d QueryRegion::bound_min() const {
  return shape == Shape::kBox ? min : (centre.array() - radius).matrix();
}

Eigen::Vector3d QueryRegion::bound_max() const {
  return shape == Shape::kBox ? max : (centre.array() + radius).matrix();
}

Status check_region(const QueryRegion& r, const MapServiceOptions& o) {
  if (r.shape == QueryRegion::Shape::kBox) {
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(r.min[a]) || !std::isfinite(r.max[a])) {
        return invalid(std::string("box: ") + kAxis[a] + " is not finite (min " + num(r.min[a]) + ", max " +
                       num(r.max[a]) + ")");
      }
    }
    for (int a = 0; a < 3; ++a) {
      if (r.min[a] > r.max[a]) {
        return invalid(std::string("box: inverted along ") + kAxis[a] + " (min " + num(r.min[a]) + " > max " +
                       num(r.max[a]) + ")");
      }
    }
    for (int a = 0; a < 3; ++a) {
      if (r.min[a] == r.max[a]) {
        return invalid(std::string("box: empty (no extent along ") + kAxis[a] + ", min = max = " + num(r.min[a]) + ")");
      }
    }
    const double edge = (r.max - r.min).maxCoeff();
    if (!(edge <= o.max_extent)) {
      return invalid("box: an edge of " + num(edge) + " m exceeds map.server.max_extent (" + num(o.max_extent) + " m)");
    }
    return ok_status();
  }
  if (r.shape != QueryRegion::Shape::kSphere) return invalid("region: unknown shape " + std::to_string(int(r.shape)));
  if (!r.centre.allFinite()) return invalid("sphere: the centre is not finite");
  if (!std::isfinite(r.radius) || !(r.radius > 0)) return invalid("sphere: radius " + num(r.radius) + " is not positive");
  if (!(2 * r.radius <= o.max_extent)) {
    return invalid("sphere: a diameter of " + num(2 * r.radius) + " m exceeds map.server.max_extent (" +
                   num(o.max_extent) + " m)");
  }
  return ok_status();
}

Status check_depth(int depth, const SurfelMapOptions& map, bool allow_all) {
  if (allow_all && depth == -1) return ok_status();
  if (depth < map.depth_min() || depth > map.depth_max) {
    return invalid("unknown depth " + std::to_string(depth) + " (the map stores depths " + std::to_string(map.depth_min()) +
                   ".." + std::to_string(map.depth_max) + (allow_all ? "; -1: all)" : ")"));
  }
  return ok_status();
}

void sort_surfels(std::vector<QueriedSurfel>& s) {
  std::sort(s.begin(), s.end(), [](const QueriedSurfel& a, const QueriedSurfel& b) { return key_less(a.key, b.key); });
}

Result<std::vector<QueriedSurfel>> query_surfels(const SurfelMap& map, const SurfelQuery& q) {
  SLICT_RETURN_IF_ERROR(check_region(q.region, map.options().server));
  SLICT_RETURN_IF_ERROR(check_depth(q.depth, map.options(), true));
  const int finest = q.depth >= 0 ? q.depth : map.options().depth_min();
  const auto cap = static_cast<size_t>(map.options().server.max_surfels);
  size_t matched = 0;
  std::vector<QueriedSurfel> out = collect(q, cap, &matched, [&](const auto& visit) {
    map.for_each_node_in_box(q.region.bound_min(), q.region.bound_max(), finest, visit);
  });
  if (matched > cap) {
    return make_error(ErrorCode::kInvalidArgument, "the query holds " + std::to_string(matched) +
                                                       " surfels, more than map.server.max_surfels (" +
                                                       std::to_string(cap) + "): ask for a smaller region or one depth");
  }
  return out;
}

std::vector<QueriedSurfel> query_surfels_exhaustive(const SurfelMap& map, const SurfelQuery& q) {
  size_t matched = 0;
  return collect(q, SIZE_MAX, &matched, [&](const auto& visit) { map.for_each_node(visit); });
}

Status check_association_counts(size_t points, size_t ranges, const MapServiceOptions& o) {
  if (points > static_cast<size_t>(o.max_points)) {
    return invalid(std::to_string(points) + " points exceed map.server.max_points (" + std::to_string(o.max_points) +
                   ")");
  }
  if (ranges != 0 && ranges != points) {
    return invalid(std::to_string(ranges) + " ranges for " + std::to_string(points) +
                   " points (give none or one per point)");
  }
  return ok_status();
}

Status check_association_points(std::span<const Eigen::Vector3d> points, std::span<const double> ranges,
                                const MapServiceOptions& o) {
  SLICT_RETURN_IF_ERROR(check_association_counts(points.size(), ranges.size(), o));
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) return invalid("point " + std::to_string(i) + " is not finite");
  }
  for (size_t i = 0; i < ranges.size(); ++i) {
    if (!std::isfinite(ranges[i])) return invalid("range " + std::to_string(i) + " is not finite");
    // The score divides by the range: a tiny one makes it infinite (fuzz_map_requests found a denormal one).
    if (ranges[i] != 0 && !(ranges[i] >= kMinAssociationRange)) {
      return invalid("range " + std::to_string(i) + " is " + std::to_string(ranges[i]) +
                     " m: give 0 (no range weighting) or at least 1 mm");
    }
  }
  return ok_status();
}

PointAssociation best_association(std::span<const SurfelMatch> matches) {
  PointAssociation a;
  a.matches = static_cast<uint32_t>(matches.size());
  const SurfelMatch* best = nullptr;
  for (const SurfelMatch& m : matches) {
    if (best == nullptr) {
      best = &m;
      continue;
    }
    const auto rank = [](const SurfelMatch& x) { return std::make_tuple(-x.score, x.voxel.depth, std::abs(x.distance)); };
    if (rank(m) < rank(*best) || (rank(m) == rank(*best) && key_less(m.voxel, best->voxel))) best = &m;
  }
  if (best != nullptr) a.best = *best;
  return a;
}

Result<std::vector<PointAssociation>> associate_points(const SurfelMap& map, std::span<const Eigen::Vector3d> points,
                                                       std::span<const double> ranges) {
  SLICT_RETURN_IF_ERROR(check_association_points(points, ranges, map.options().server));
  AssociationBatch batch;
  map.associate_batch(points, ranges, map.options().association, batch);
  std::vector<PointAssociation> out(points.size());
  for (size_t i = 0; i < points.size(); ++i) out[i] = best_association(batch.of(i));
  return out;
}

}  // namespace slict::mapping
