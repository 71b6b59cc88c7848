#pragma once
// Walks the cells of a uniform 2-D grid that a ray crosses, in order (a digital differential
// analyser, Amanatides and Woo 1987), over x and y only.
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace slict::sim {

struct Grid2 {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  double cell = 1.0;
  int nx = 0, ny = 0;

  Eigen::Vector2d max() const { return min + cell * Eigen::Vector2d(nx, ny); }
  int clamp_x(double x) const { return std::clamp(static_cast<int>(std::floor((x - min.x()) / cell)), 0, nx - 1); }
  int clamp_y(double y) const { return std::clamp(static_cast<int>(std::floor((y - min.y()) / cell)), 0, ny - 1); }
  size_t index(int ix, int iy) const { return static_cast<size_t>(iy) * static_cast<size_t>(nx) + static_cast<size_t>(ix); }
};

/// The part [t0, t1] of the ray o + t d (d in x-y, any length) inside the grid's rectangle; false when
/// it misses.
inline bool clip_to_grid(const Grid2& g, const Eigen::Vector2d& o, const Eigen::Vector2d& d, double& t0, double& t1) {
  const Eigen::Vector2d hi = g.max();
  for (int a = 0; a < 2; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < g.min[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (g.min[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 && g.nx > 0 && g.ny > 0;
}

/// Calls visit(ix, iy, t_enter, t_exit) for the cells the ray crosses within [t0, t1] (already clipped
/// to the grid), nearest first, until visit returns true or `limit()` falls before the next cell.
template <class Visit, class Limit>
void walk_grid(const Grid2& g, const Eigen::Vector2d& o, const Eigen::Vector2d& d, double t0, double t1, Visit&& visit,
               Limit&& limit) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Eigen::Vector2d entry = o + t0 * d;
  int cell[2] = {g.clamp_x(entry.x()), g.clamp_y(entry.y())};
  const int n[2] = {g.nx, g.ny};
  int step[2];
  double t_next[2], t_delta[2];
  for (int a = 0; a < 2; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      step[a] = 0;
      t_next[a] = t_delta[a] = kInf;
      continue;
    }
    step[a] = d[a] > 0 ? 1 : -1;
    const double boundary = g.min[a] + g.cell * (cell[a] + (d[a] > 0 ? 1 : 0));
    t_next[a] = (boundary - o[a]) / d[a];
    t_delta[a] = g.cell / std::abs(d[a]);
  }
  double t_enter = t0;
  while (true) {
    const int axis = t_next[0] < t_next[1] ? 0 : 1;
    const double t_exit = std::min(t_next[axis], t1);
    if (visit(cell[0], cell[1], t_enter, t_exit)) return;
    if (t_next[axis] >= std::min(t1, limit())) return;
    cell[axis] += step[axis];
    if (cell[axis] < 0 || cell[axis] >= n[axis]) return;
    t_enter = t_next[axis];
    t_next[axis] += t_delta[axis];
  }
}

}  // namespace slict::sim
