#pragma once
// Analytic surfaces of a simulated world: boxes, finite cylinders and ellipsoids in their own frames,
// unbounded planes, and a smooth heightfield ground. Each casts rays exactly and gives the distance of
// a point to its surface (exact for boxes, cylinders and planes; first order for ellipsoids and the
// heightfield, exact on the surface).
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "slict/interfaces/pose.hpp"

namespace slict::sim {

struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // unit length
  double t_min = 0.0;   // m along the ray
  double t_max = 1e9;
};

struct Hit {
  double t = 0.0;                                  // m along the ray
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // world frame, unit (either side)
  float reflectivity = 0.0F;                       // 0..1
};

enum class Shape { kBox = 0, kCylinder = 1, kEllipsoid = 2 };

/// A bounded solid. Box: half extents; cylinder: axis along local z, half_size = (radius, unused,
/// half height); ellipsoid: radii along the local axes.
class Primitive {
 public:
  Primitive(Shape shape, const Pose& T_world_local, const Eigen::Vector3d& half_size, float reflectivity);

  Shape shape() const { return shape_; }
  const Pose& T_world_local() const { return T_world_local_; }
  const Eigen::Vector3d& half_size() const { return half_size_; }
  float reflectivity() const { return reflectivity_; }
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }

  /// Nearest intersection with t in [ray.t_min, t_best); updates `hit` and returns true when found.
  bool intersect(const Ray& ray, Hit& hit) const;
  /// Unsigned distance from a world point to the surface.
  double distance(const Eigen::Vector3d& p_world) const;
  /// True when the world point is inside the solid.
  bool contains(const Eigen::Vector3d& p_world) const;

 private:
  bool intersect_local(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double& t,
                       Eigen::Vector3d& n_local) const;

  Shape shape_;
  Pose T_world_local_;
  Eigen::Matrix3d R_world_local_;
  Eigen::Vector3d half_size_;
  float reflectivity_;
  Eigen::AlignedBox3d bounds_;
};

/// The plane n . x = offset (n unit).
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  float reflectivity = 0.3F;

  bool intersect(const Ray& ray, Hit& hit) const;
  double distance(const Eigen::Vector3d& p) const { return std::abs(normal.dot(p) - offset); }
};

/// One term a sin(kx x + ky y + phase) of a heightfield.
struct Wave {
  double amplitude = 0.0;  // m
  double kx = 0.0;         // rad/m
  double ky = 0.0;
  double phase = 0.0;      // rad
};

/// Ground z = base + sum of waves: smooth, uneven, unbounded.
class Heightfield {
 public:
  Heightfield() = default;
  Heightfield(double base, std::vector<Wave> waves, float reflectivity);

  double height(double x, double y) const;
  Eigen::Vector2d gradient(double x, double y) const;
  bool intersect(const Ray& ray, Hit& hit) const;
  double distance(const Eigen::Vector3d& p) const;
  float reflectivity() const { return reflectivity_; }

 private:
  double gap(const Ray& ray, double t) const;

  double base_ = 0.0;
  std::vector<Wave> waves_;
  float reflectivity_ = 0.3F;
  double max_amplitude_ = 0.0;  // sum |a|
  double max_slope_ = 0.0;      // sum |a| |k|, a bound on |grad h|
};

}  // namespace slict::sim
