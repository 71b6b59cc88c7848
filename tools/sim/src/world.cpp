#include "slict/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace slict::sim {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

void World::build(double cell_size) {
  cell_ = cell_size;
  cell_start_.clear();
  cell_items_.clear();
  nx_ = ny_ = 0;
  built_ = true;
  if (primitives_.empty()) return;
  Eigen::AlignedBox3d all;
  for (const Primitive& p : primitives_) all.extend(p.bounds());
  grid_min_ = all.min().head<2>();
  const Eigen::Vector2d extent = all.max().head<2>() - grid_min_;
  nx_ = std::max(1, static_cast<int>(std::ceil(extent.x() / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(extent.y() / cell_)));
  // Two passes: count, then fill (compressed rows).
  std::vector<uint32_t> counts(static_cast<size_t>(nx_) * static_cast<size_t>(ny_) + 1, 0);
  auto for_cells = [&](const Primitive& p, auto&& fn) {
    const Cell lo = cell_of(p.bounds().min().x(), p.bounds().min().y());
    const Cell hi = cell_of(p.bounds().max().x(), p.bounds().max().y());
    for (int iy = lo.iy; iy <= hi.iy; ++iy) {
      for (int ix = lo.ix; ix <= hi.ix; ++ix) fn(cell_index(ix, iy));
    }
  };
  for (const Primitive& p : primitives_) for_cells(p, [&](size_t c) { ++counts[c + 1]; });
  for (size_t c = 1; c < counts.size(); ++c) counts[c] += counts[c - 1];
  cell_start_ = counts;
  cell_items_.resize(counts.back());
  std::vector<uint32_t> fill(counts.begin(), counts.end() - 1);
  for (size_t i = 0; i < primitives_.size(); ++i) {
    for_cells(primitives_[i], [&](size_t c) { cell_items_[fill[c]++] = static_cast<uint32_t>(i); });
  }
}

World::Cell World::cell_of(double x, double y) const {
  const int ix = static_cast<int>(std::floor((x - grid_min_.x()) / cell_));
  const int iy = static_cast<int>(std::floor((y - grid_min_.y()) / cell_));
  return {std::clamp(ix, 0, nx_ - 1), std::clamp(iy, 0, ny_ - 1)};
}

void World::cast_grid(const Ray& ray, Hit& hit, bool& found) const {
  if (!built_) {
    for (const Primitive& p : primitives_) found = p.intersect(ray, hit) || found;
    return;
  }
  if (nx_ == 0) return;
  // Clip the ray to the grid's x-y rectangle.
  double t0 = ray.t_min, t1 = hit.t;
  const Eigen::Vector2d o = ray.origin.head<2>(), d = ray.direction.head<2>();
  const Eigen::Vector2d grid_max = grid_min_ + cell_ * Eigen::Vector2d(nx_, ny_);
  for (int a = 0; a < 2; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < grid_min_[a] || o[a] > grid_max[a]) return;
      continue;
    }
    double ta = (grid_min_[a] - o[a]) / d[a], tb = (grid_max[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return;
  // 2-D digital differential analyser (Amanatides and Woo 1987) from the entry point.
  const Eigen::Vector2d entry = o + t0 * d;
  Cell c = cell_of(entry.x(), entry.y());
  int step[2];
  double t_next[2], t_delta[2];
  const int index[2] = {c.ix, c.iy};
  for (int a = 0; a < 2; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      step[a] = 0;
      t_next[a] = t_delta[a] = kInf;
      continue;
    }
    step[a] = d[a] > 0 ? 1 : -1;
    const double boundary = grid_min_[a] + cell_ * (index[a] + (d[a] > 0 ? 1 : 0));
    t_next[a] = (boundary - o[a]) / d[a];
    t_delta[a] = cell_ / std::abs(d[a]);
  }
  while (true) {
    const size_t ci = cell_index(c.ix, c.iy);
    for (uint32_t k = cell_start_[ci]; k < cell_start_[ci + 1]; ++k) {
      found = primitives_[cell_items_[k]].intersect(ray, hit) || found;
    }
    const int axis = t_next[0] < t_next[1] ? 0 : 1;
    const double t_exit = t_next[axis];
    if (t_exit >= std::min(t1, hit.t)) return;
    if (axis == 0) c.ix += step[0]; else c.iy += step[1];
    if (c.ix < 0 || c.ix >= nx_ || c.iy < 0 || c.iy >= ny_) return;
    t_next[axis] += t_delta[axis];
  }
}

std::optional<Hit> World::cast(const Ray& ray) const {
  Hit hit;
  hit.t = ray.t_max;
  bool found = false;
  for (const Plane& plane : planes_) found = plane.intersect(ray, hit) || found;
  cast_grid(ray, hit, found);
  if (ground_) found = ground_->intersect(ray, hit) || found;
  if (!found) return std::nullopt;
  return hit;
}

double World::distance(const Eigen::Vector3d& p, double radius) const {
  double best = radius;
  for (const Plane& plane : planes_) best = std::min(best, plane.distance(p));
  if (ground_) best = std::min(best, ground_->distance(p));
  auto consider = [&](const Primitive& prim) {
    if (prim.bounds().exteriorDistance(p) < best) best = std::min(best, prim.distance(p));
  };
  if (!built_ || nx_ == 0) {
    for (const Primitive& prim : primitives_) consider(prim);
    return best;
  }
  const Cell lo = cell_of(p.x() - radius, p.y() - radius);
  const Cell hi = cell_of(p.x() + radius, p.y() + radius);
  for (int iy = lo.iy; iy <= hi.iy; ++iy) {
    for (int ix = lo.ix; ix <= hi.ix; ++ix) {
      const size_t ci = cell_index(ix, iy);
      for (uint32_t k = cell_start_[ci]; k < cell_start_[ci + 1]; ++k) consider(primitives_[cell_items_[k]]);
    }
  }
  return best;
}

bool World::inside(const Eigen::Vector3d& p) const {
  if (ground_ && p.z() < ground_->height(p.x(), p.y())) return true;
  auto test = [&](const Primitive& prim) { return prim.bounds().contains(p) && prim.contains(p); };
  if (!built_ || nx_ == 0) return std::any_of(primitives_.begin(), primitives_.end(), test);
  const Cell c = cell_of(p.x(), p.y());
  const size_t ci = cell_index(c.ix, c.iy);
  for (uint32_t k = cell_start_[ci]; k < cell_start_[ci + 1]; ++k) {
    if (test(primitives_[cell_items_[k]])) return true;
  }
  return false;
}

double World::ground_height(double x, double y) const {
  if (ground_) return ground_->height(x, y);
  double z = -kInf;
  for (const Plane& plane : planes_) {
    if (plane.normal.z() > 0.999) z = std::max(z, plane.offset / plane.normal.z());
  }
  return std::isfinite(z) ? z : 0.0;
}

}  // namespace slict::sim
