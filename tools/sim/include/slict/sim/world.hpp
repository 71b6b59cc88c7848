#pragma once
// A simulated world: bounded primitives in a uniform 2-D grid over x, y (worlds are mostly 2.5-D:
// streets, forests, corridors), plus unbounded planes and an optional heightfield ground.
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "slict/sim/geometry.hpp"
#include "slict/sim/grid_walk.hpp"

namespace slict::sim {

class World {
 public:
  void add(const Primitive& primitive) { primitives_.push_back(primitive); built_ = false; }
  void add(const Plane& plane) { planes_.push_back(plane); }
  void set_ground(const Heightfield& ground) { ground_ = ground; }

  /// Builds the grid (cell edge in m). Until then cast() and distance() test every primitive.
  /// Adding a primitive afterwards drops the grid; build() again.
  void build(double cell_size = 4.0);

  /// Nearest surface along the ray in [t_min, t_max].
  std::optional<Hit> cast(const Ray& ray) const;
  /// Distance from p to the nearest surface, or `radius` when no surface is within `radius`.
  double distance(const Eigen::Vector3d& p, double radius = 1.0) const;
  /// True when p is inside a primitive or under the heightfield ground.
  bool inside(const Eigen::Vector3d& p) const;
  /// Height of the ground under (x, y): the heightfield, else the highest horizontal plane, else 0.
  double ground_height(double x, double y) const;

  const std::vector<Primitive>& primitives() const { return primitives_; }
  const std::vector<Plane>& planes() const { return planes_; }
  const std::optional<Heightfield>& ground() const { return ground_; }
  size_t size() const { return primitives_.size() + planes_.size() + (ground_ ? 1 : 0); }

 private:
  void cast_grid(const Ray& ray, Hit& hit, bool& found) const;

  std::vector<Primitive> primitives_;
  std::vector<Plane> planes_;
  std::optional<Heightfield> ground_;

  // Grid in compressed rows: the primitives of cell c are cell_items_[cell_start_[c] .. cell_start_[c+1]).
  bool built_ = false;
  Grid2 grid_;
  std::vector<uint32_t> cell_start_;
  std::vector<uint32_t> cell_items_;
};

}  // namespace slict::sim
