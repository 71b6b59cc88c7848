#include "slict/sim/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace slict::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kParallel = 1e-12;

/// Roots of a t^2 + 2 b t + c = 0 in ascending order; false when there are none.
bool solve_quadratic(double a, double b, double c, double& t0, double& t1) {
  if (a < kParallel) return false;
  const double disc = b * b - a * c;
  if (disc < 0.0) return false;
  const double s = std::sqrt(disc);
  // Numerically stable pair: q = -(b + sign(b) s), roots q/a and c/q.
  const double q = -(b + std::copysign(s, b));
  t0 = q / a;
  t1 = (q != 0.0) ? c / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  return true;
}

bool box_local(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& h, double t_min, double& t,
               Eigen::Vector3d& n) {
  double t_near = -kInf, t_far = kInf;
  int axis_near = 0, axis_far = 0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < kParallel) {
      if (std::abs(o[i]) > h[i]) return false;
      continue;
    }
    double t1 = (-h[i] - o[i]) / d[i];
    double t2 = (h[i] - o[i]) / d[i];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) { t_near = t1; axis_near = i; }
    if (t2 < t_far) { t_far = t2; axis_far = i; }
  }
  if (t_near > t_far) return false;
  const int axis = t_near >= t_min ? axis_near : axis_far;
  t = t_near >= t_min ? t_near : t_far;  // from inside, the exit face
  if (t < t_min) return false;
  n = Eigen::Vector3d::Zero();
  n[axis] = d[axis] > 0 ? -1.0 : 1.0;
  return true;
}

bool cylinder_local(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double h, double t_min, double& t,
                    Eigen::Vector3d& n) {
  double best = kInf;
  double t0 = 0, t1 = 0;
  if (solve_quadratic(d.x() * d.x() + d.y() * d.y(), o.x() * d.x() + o.y() * d.y(),
                      o.x() * o.x() + o.y() * o.y() - r * r, t0, t1)) {
    for (double tc : {t0, t1}) {
      if (tc >= t_min && tc < best && std::abs(o.z() + tc * d.z()) <= h) {
        best = tc;
        const Eigen::Vector3d p = o + tc * d;
        n = Eigen::Vector3d(p.x(), p.y(), 0.0) / r;
      }
    }
  }
  if (std::abs(d.z()) > kParallel) {
    for (double zc : {-h, h}) {
      const double tc = (zc - o.z()) / d.z();
      const Eigen::Vector3d p = o + tc * d;
      if (tc >= t_min && tc < best && p.x() * p.x() + p.y() * p.y() <= r * r) {
        best = tc;
        n = Eigen::Vector3d(0.0, 0.0, zc > 0 ? 1.0 : -1.0);
      }
    }
  }
  t = best;
  return best < kInf;
}

bool ellipsoid_local(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& radii, double t_min,
                     double& t, Eigen::Vector3d& n) {
  const Eigen::Vector3d os = o.cwiseQuotient(radii);
  const Eigen::Vector3d ds = d.cwiseQuotient(radii);
  double t0 = 0, t1 = 0;
  if (!solve_quadratic(ds.squaredNorm(), os.dot(ds), os.squaredNorm() - 1.0, t0, t1)) return false;
  t = t0 >= t_min ? t0 : t1;
  if (t < t_min) return false;
  n = (o + t * d).cwiseQuotient(radii.cwiseProduct(radii)).normalized();
  return true;
}

/// Axis-aligned bounds of a local box of half extents h under rotation R: |R| h.
Eigen::AlignedBox3d rotated_bounds(const Eigen::Matrix3d& R, const Eigen::Vector3d& c, const Eigen::Vector3d& h) {
  const Eigen::Vector3d e = R.cwiseAbs() * h;
  return Eigen::AlignedBox3d(c - e, c + e);
}

/// Exact bounds of an ellipsoid: extent_i = sqrt(sum_j (R_ij r_j)^2).
Eigen::AlignedBox3d ellipsoid_bounds(const Eigen::Matrix3d& R, const Eigen::Vector3d& c, const Eigen::Vector3d& r) {
  const Eigen::Vector3d e = (R * r.asDiagonal()).rowwise().norm();
  return Eigen::AlignedBox3d(c - e, c + e);
}

/// The root of f in [a, b] (f(a) > 0 >= f(b)) by the Illinois variant of regula falsi, to 10 nm.
template <class F>
double refine_crossing(double a, double fa, double b, double fb, F&& f) {
  double root = b;
  int side = 0;
  for (int k = 0; k < 60 && b - a > 1e-8; ++k) {
    root = (a * fb - b * fa) / (fb - fa);
    const double fc = f(root);
    if (std::abs(fc) < 1e-8) break;
    if (fc > 0.0) {
      a = root;
      fa = fc;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      b = root;
      fb = fc;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
  }
  return root;
}

}  // namespace

Primitive::Primitive(Shape shape, const Pose& T_world_local, const Eigen::Vector3d& half_size, float reflectivity)
    : shape_(shape),
      T_world_local_(T_world_local),
      R_world_local_(T_world_local.R()),
      half_size_(half_size),
      reflectivity_(reflectivity) {
  if (shape_ == Shape::kCylinder) half_size_.y() = half_size_.x();
  bounds_ = shape_ == Shape::kEllipsoid ? ellipsoid_bounds(R_world_local_, T_world_local_.p, half_size_)
                                        : rotated_bounds(R_world_local_, T_world_local_.p, half_size_);
}

bool Primitive::intersect_local(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double& t,
                                Eigen::Vector3d& n_local) const {
  switch (shape_) {
    case Shape::kBox: return box_local(o, d, half_size_, t_min, t, n_local);
    case Shape::kCylinder: return cylinder_local(o, d, half_size_.x(), half_size_.z(), t_min, t, n_local);
    case Shape::kEllipsoid: return ellipsoid_local(o, d, half_size_, t_min, t, n_local);
  }
  return false;
}

bool Primitive::intersect(const Ray& ray, Hit& hit) const {
  const Eigen::Vector3d o = R_world_local_.transpose() * (ray.origin - T_world_local_.p);
  const Eigen::Vector3d d = R_world_local_.transpose() * ray.direction;
  double t = 0;
  Eigen::Vector3d n_local;
  if (!intersect_local(o, d, ray.t_min, t, n_local) || t >= hit.t) return false;
  hit.t = t;
  hit.normal = R_world_local_ * n_local;
  hit.reflectivity = reflectivity_;
  return true;
}

double Primitive::distance(const Eigen::Vector3d& p_world) const {
  const Eigen::Vector3d p = R_world_local_.transpose() * (p_world - T_world_local_.p);
  switch (shape_) {
    case Shape::kBox: {
      const Eigen::Vector3d q = p.cwiseAbs() - half_size_;
      const double outside = q.cwiseMax(0.0).norm();
      const double inside = std::min(q.maxCoeff(), 0.0);
      return std::abs(outside + inside);
    }
    case Shape::kCylinder: {
      const Eigen::Vector2d q(std::hypot(p.x(), p.y()) - half_size_.x(), std::abs(p.z()) - half_size_.z());
      return std::abs(std::min(q.maxCoeff(), 0.0) + q.cwiseMax(0.0).norm());
    }
    case Shape::kEllipsoid: {
      // k0 (k0 - 1) / k1 with k0 = |p / r|, k1 = |p / r^2|: first order in the distance, exact on the surface.
      const double k0 = p.cwiseQuotient(half_size_).norm();
      const double k1 = p.cwiseQuotient(half_size_.cwiseProduct(half_size_)).norm();
      if (k1 <= 0.0) return half_size_.minCoeff();
      return std::abs(k0 * (k0 - 1.0) / k1);
    }
  }
  return kInf;
}

bool Primitive::contains(const Eigen::Vector3d& p_world) const {
  const Eigen::Vector3d p = R_world_local_.transpose() * (p_world - T_world_local_.p);
  switch (shape_) {
    case Shape::kBox: return (p.cwiseAbs() - half_size_).maxCoeff() < 0.0;
    case Shape::kCylinder: return std::hypot(p.x(), p.y()) < half_size_.x() && std::abs(p.z()) < half_size_.z();
    case Shape::kEllipsoid: return p.cwiseQuotient(half_size_).squaredNorm() < 1.0;
  }
  return false;
}

bool Plane::intersect(const Ray& ray, Hit& hit) const {
  const double denom = normal.dot(ray.direction);
  if (std::abs(denom) < kParallel) return false;
  const double t = (offset - normal.dot(ray.origin)) / denom;
  if (t < ray.t_min || t >= hit.t) return false;
  hit.t = t;
  hit.normal = normal;
  hit.reflectivity = reflectivity;
  return true;
}

Heightfield::Heightfield(double base, std::vector<Wave> waves, float reflectivity)
    : base_(base), waves_(std::move(waves)), reflectivity_(reflectivity) {
  for (const Wave& w : waves_) {
    max_amplitude_ += std::abs(w.amplitude);
    max_slope_ += std::abs(w.amplitude) * std::hypot(w.kx, w.ky);
  }
}

double Heightfield::height(double x, double y) const {
  double z = base_;
  for (const Wave& w : waves_) z += w.amplitude * std::sin(w.kx * x + w.ky * y + w.phase);
  return z;
}

Eigen::Vector2d Heightfield::gradient(double x, double y) const {
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  for (const Wave& w : waves_) {
    const double c = w.amplitude * std::cos(w.kx * x + w.ky * y + w.phase);
    g += c * Eigen::Vector2d(w.kx, w.ky);
  }
  return g;
}

double Heightfield::gap(const Ray& ray, double t) const {
  const Eigen::Vector3d p = ray.origin + t * ray.direction;
  return p.z() - height(p.x(), p.y());
}

bool Heightfield::intersect(const Ray& ray, Hit& hit) const {
  // Clip to the slab base +- sum|a| the surface lives in.
  const double z_lo = base_ - max_amplitude_, z_hi = base_ + max_amplitude_;
  double t0 = ray.t_min, t1 = std::min(ray.t_max, hit.t);
  const double oz = ray.origin.z(), dz = ray.direction.z();
  if (std::abs(dz) < kParallel) {
    if (oz < z_lo || oz > z_hi) return false;
  } else {
    double ta = (z_lo - oz) / dz, tb = (z_hi - oz) / dz;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return false;
  // Sphere tracing: along the unit ray d gap/dt = d_z - grad h . d_xy >= d_z - L |d_xy|, so the gap
  // shrinks at most at rate L |d_xy| - d_z, and a step of gap / rate cannot cross the surface (a ray
  // for which the rate is not positive never reaches it). Near the surface, steps of 2 % of the
  // range (>= 5 cm) find the sign change.
  const double rate = max_slope_ * ray.direction.head<2>().norm() - dz;
  if (rate <= 0.0) return false;
  double t_prev = t0, g_prev = gap(ray, t0);
  if (g_prev <= 0.0) return false;  // starts under the ground: sees nothing of it
  for (int iter = 0; iter < 4096 && t_prev < t1; ++iter) {
    const double step = std::max(g_prev / rate, std::max(0.05, 0.02 * t_prev));
    const double t = std::min(t_prev + step, t1);
    const double g = gap(ray, t);
    if (g <= 0.0) {
      const double t_hit = refine_crossing(t_prev, g_prev, t, g, [&](double x) { return gap(ray, x); });
      if (t_hit >= hit.t) return false;
      const Eigen::Vector3d p = ray.origin + t_hit * ray.direction;
      const Eigen::Vector2d grad = gradient(p.x(), p.y());
      hit.t = t_hit;
      hit.normal = Eigen::Vector3d(-grad.x(), -grad.y(), 1.0).normalized();
      hit.reflectivity = reflectivity_;
      return true;
    }
    t_prev = t;
    g_prev = g;
  }
  return false;
}

double Heightfield::distance(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d g = gradient(p.x(), p.y());
  return std::abs(p.z() - height(p.x(), p.y())) / std::sqrt(1.0 + g.squaredNorm());
}

}  // namespace slict::sim
