#include "sim_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "slict/interfaces/lie.hpp"

namespace slict::loop::test {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = 1e-9;

double hit_plane(const Plane& pl, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const double denom = pl.n.dot(d);
  if (std::abs(denom) < kEps) return -1;
  return (pl.d - pl.n.dot(o)) / denom;
}

/// Slab method: entry distance of the ray into the box (the first face hit from outside).
double hit_box(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t0 = -std::numeric_limits<double>::infinity();
  double t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < kEps) {
      if (o[i] < b.lo[i] || o[i] > b.hi[i]) return -1;
      continue;
    }
    double a = (b.lo[i] - o[i]) / d[i];
    double c = (b.hi[i] - o[i]) / d[i];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  if (t0 > t1 || t0 <= 0) return -1;
  return t0;
}

double hit_cylinder(const Cylinder& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector2d oc = o.head<2>() - c.center;
  const Eigen::Vector2d dd = d.head<2>();
  const double a = dd.squaredNorm();
  if (a < kEps) return -1;
  const double b = oc.dot(dd);
  const double disc = b * b - a * (oc.squaredNorm() - c.radius * c.radius);
  if (disc < 0) return -1;
  const double t = (-b - std::sqrt(disc)) / a;
  if (t <= 0) return -1;
  const double z = o.z() + t * d.z();
  return (z >= c.z_lo && z <= c.z_hi) ? t : -1;
}

}  // namespace

double Scene::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_t) const {
  double best = max_t + 1;
  auto consider = [&](double t) {
    if (t > 0 && t < best) best = t;
  };
  for (const Plane& p : planes) consider(hit_plane(p, o, d));
  for (const Box& b : boxes) consider(hit_box(b, o, d));
  for (const Cylinder& c : cylinders) consider(hit_cylinder(c, o, d));
  return best <= max_t ? best : -1;
}

Points scan(const Scene& scene, const Pose& T_world_sensor, const LidarModel& lidar, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, lidar.range_noise > 0 ? lidar.range_noise : 1.0);
  const Eigen::Matrix3d R = T_world_sensor.R();
  Points out;
  for (int ring = 0; ring < lidar.rings; ++ring) {
    const double s = lidar.rings > 1 ? static_cast<double>(ring) / (lidar.rings - 1) : 0.5;
    const double el = (lidar.min_elevation_deg + s * (lidar.max_elevation_deg - lidar.min_elevation_deg)) * kPi / 180;
    for (int k = 0; k < lidar.azimuth_steps; ++k) {
      const double az = 2 * kPi * k / lidar.azimuth_steps;
      const Eigen::Vector3d d_sensor(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const double t = scene.cast(T_world_sensor.p, R * d_sensor, lidar.max_range);
      if (t <= 0) continue;
      const double range = lidar.range_noise > 0 ? t + lidar.range_noise * noise(rng) : t;
      out.push_back(range * d_sensor);
    }
  }
  return out;
}

Scene courtyard() {
  Scene s;
  s.planes.push_back({Eigen::Vector3d::UnitZ(), 0.0});  // ground
  // Walls: the yard is [-20, 20] x [-15, 15]; each wall is a thin box, 6 m high.
  s.boxes.push_back({{-20.5, -15.5, 0}, {20.5, -15.0, 6}});
  s.boxes.push_back({{-20.5, 15.0, 0}, {20.5, 15.5, 6}});
  s.boxes.push_back({{-20.5, -15.5, 0}, {-20.0, 15.5, 6}});
  s.boxes.push_back({{20.0, -15.5, 0}, {20.5, 15.5, 4}});
  // Irregular boxes and columns.
  s.boxes.push_back({{-12, -9, 0}, {-9, -6.5, 2.5}});
  s.boxes.push_back({{6, 4, 0}, {10, 5.5, 1.8}});
  s.boxes.push_back({{-4, 8, 0}, {-2.5, 12, 3.2}});
  s.boxes.push_back({{13, -10, 0}, {15.5, -8.5, 5.0}});
  s.boxes.push_back({{-17, 2, 0}, {-15, 5, 1.2}});
  s.cylinders.push_back({{3, -6}, 0.4, 0, 5});
  s.cylinders.push_back({{-7, 3}, 0.6, 0, 4});
  s.cylinders.push_back({{12, 9}, 0.3, 0, 6});
  s.cylinders.push_back({{-14, -12}, 0.8, 0, 3});
  return s;
}

Scene corridor() {
  Scene s;
  s.planes.push_back({Eigen::Vector3d::UnitZ(), 0.0});
  s.planes.push_back({Eigen::Vector3d::UnitZ(), 3.0});
  s.planes.push_back({Eigen::Vector3d::UnitY(), 2.0});
  s.planes.push_back({Eigen::Vector3d::UnitY(), -2.0});
  return s;
}

std::shared_ptr<const PointCloud> to_cloud(const Points& points) {
  auto cloud = std::make_shared<PointCloud>();
  cloud->points.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    Point q;
    q.x = static_cast<float>(p.x());
    q.y = static_cast<float>(p.y());
    q.z = static_cast<float>(p.z());
    cloud->points.push_back(q);
  }
  return cloud;
}

Pose yaw_pose(double yaw, const Eigen::Vector3d& p) {
  return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())), p);
}

double rotation_error_deg(const Pose& a, const Pose& b) {
  return lie::log_quat(a.q.conjugate() * b.q).norm() * 180.0 / kPi;
}

double translation_error(const Pose& a, const Pose& b) { return (a.inverse() * b).p.norm(); }

}  // namespace slict::loop::test
