#include "slict/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace slict::sim {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

void World::build(double cell_size) {
  grid_ = Grid2{};
  grid_.cell = cell_size;
  cell_start_.clear();
  cell_items_.clear();
  built_ = true;
  if (primitives_.empty()) return;
  Eigen::AlignedBox3d all;
  for (const Primitive& p : primitives_) all.extend(p.bounds());
  grid_.min = all.min().head<2>();
  const Eigen::Vector2d extent = all.max().head<2>() - grid_.min;
  grid_.nx = std::max(1, static_cast<int>(std::ceil(extent.x() / cell_size)));
  grid_.ny = std::max(1, static_cast<int>(std::ceil(extent.y() / cell_size)));
  // Two passes: count, then fill (compressed rows).
  std::vector<uint32_t> counts(static_cast<size_t>(grid_.nx) * static_cast<size_t>(grid_.ny) + 1, 0);
  auto for_cells = [&](const Primitive& p, auto&& fn) {
    const Eigen::AlignedBox3d& b = p.bounds();
    for (int iy = grid_.clamp_y(b.min().y()); iy <= grid_.clamp_y(b.max().y()); ++iy) {
      for (int ix = grid_.clamp_x(b.min().x()); ix <= grid_.clamp_x(b.max().x()); ++ix) fn(grid_.index(ix, iy));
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

void World::cast_grid(const Ray& ray, Hit& hit, bool& found) const {
  if (!built_) {
    for (const Primitive& p : primitives_) found = p.intersect(ray, hit) || found;
    return;
  }
  double t0 = ray.t_min, t1 = hit.t;
  const Eigen::Vector2d o = ray.origin.head<2>(), d = ray.direction.head<2>();
  if (!clip_to_grid(grid_, o, d, t0, t1)) return;
  // A hit before the exit of the current cell cannot be beaten by a later cell.
  walk_grid(
      grid_, o, d, t0, t1,
      [&](int ix, int iy, double, double) {
        const size_t ci = grid_.index(ix, iy);
        for (uint32_t k = cell_start_[ci]; k < cell_start_[ci + 1]; ++k) {
          found = primitives_[cell_items_[k]].intersect(ray, hit) || found;
        }
        return false;
      },
      [&] { return hit.t; });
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
  if (!built_ || grid_.nx == 0) {
    for (const Primitive& prim : primitives_) consider(prim);
    return best;
  }
  for (int iy = grid_.clamp_y(p.y() - radius); iy <= grid_.clamp_y(p.y() + radius); ++iy) {
    for (int ix = grid_.clamp_x(p.x() - radius); ix <= grid_.clamp_x(p.x() + radius); ++ix) {
      const size_t ci = grid_.index(ix, iy);
      for (uint32_t k = cell_start_[ci]; k < cell_start_[ci + 1]; ++k) consider(primitives_[cell_items_[k]]);
    }
  }
  return best;
}

bool World::inside(const Eigen::Vector3d& p) const {
  if (ground_ && p.z() < ground_->height(p.x(), p.y())) return true;
  auto test = [&](const Primitive& prim) { return prim.bounds().contains(p) && prim.contains(p); };
  if (!built_ || grid_.nx == 0) return std::any_of(primitives_.begin(), primitives_.end(), test);
  const size_t ci = grid_.index(grid_.clamp_x(p.x()), grid_.clamp_y(p.y()));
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
