#include "slict/sim/worlds.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "slict/sim/random.hpp"

namespace slict::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kKerb = 0.15;      // m, height of the sidewalks
constexpr double kSidewalk = 2.5;   // m from kerb to facade

float reflect(double r) { return static_cast<float>(r); }

Pose pose_yaw(const Eigen::Vector3d& p, double yaw) { return Pose(quaternion_from_ypr(yaw, 0.0, 0.0), p); }

/// One side of a block: kerb line from `a` along unit `u`, `out` the unit normal into the street.
struct Side {
  Eigen::Vector2d a, u, out;
  double length;
};

Eigen::Vector3d at(const Eigen::Vector2d& xy, double z) { return {xy.x(), xy.y(), z}; }

void add_buildings(World& w, const Side& s, const UrbanOptions& o, SequenceRng& rng) {
  const double yaw = std::atan2(s.u.y(), s.u.x());
  for (double along = 0.0; along < s.length;) {
    const double width = std::min(rng.uniform(8.0, 20.0), s.length - along);
    if (rng.uniform() >= o.gap_probability && width > 3.0) {
      const double depth = rng.uniform(10.0, 14.0), height = rng.uniform(o.building_height_min, o.building_height_max);
      const Eigen::Vector2d c = s.a + (along + 0.5 * width) * s.u - (kSidewalk + 0.5 * depth) * s.out;
      w.add(Primitive(Shape::kBox, pose_yaw(at(c, kKerb + 0.5 * height), yaw),
                      Eigen::Vector3d(0.5 * width, 0.5 * depth, 0.5 * height), reflect(rng.uniform(0.4, 0.8))));
    }
    along += width;
  }
}

void add_poles(World& w, const Side& s, const UrbanOptions& o, SequenceRng& rng) {
  if (o.pole_spacing <= 0.0) return;
  for (double along = 0.5 * o.pole_spacing; along < s.length - 1.0; along += o.pole_spacing) {
    const double height = rng.uniform(4.0, 8.0), radius = rng.uniform(0.08, 0.15);
    const Eigen::Vector2d c = s.a + (along + rng.uniform(-2.0, 2.0)) * s.u - 0.8 * s.out;
    w.add(Primitive(Shape::kCylinder, Pose(Eigen::Quaterniond::Identity(), at(c, kKerb + 0.5 * height)),
                    Eigen::Vector3d(radius, radius, 0.5 * height), reflect(rng.uniform(0.5, 0.9))));
  }
}

/// Parked cars in 6 m slots beside the kerb, none within 8 m of a corner: a body box and a cabin box.
void add_cars(World& w, const Side& s, const UrbanOptions& o, SequenceRng& rng) {
  const double yaw = std::atan2(s.u.y(), s.u.x());
  for (double along = 8.0; along + 6.0 < s.length - 8.0; along += 6.0) {
    if (rng.uniform() >= o.car_probability) continue;
    const Eigen::Vector2d c = s.a + (along + 3.0 + rng.uniform(-0.5, 0.5)) * s.u + rng.uniform(1.7, 2.0) * s.out;
    const float r = reflect(rng.uniform(0.2, 0.9));
    const double car_yaw = yaw + rng.uniform(-3.0, 3.0) * kDeg;
    w.add(Primitive(Shape::kBox, pose_yaw(at(c, 0.7), car_yaw), Eigen::Vector3d(2.2, 0.9, 0.4), r));
    const Eigen::Vector2d cabin = c - 0.2 * Eigen::Vector2d(std::cos(car_yaw), std::sin(car_yaw));
    w.add(Primitive(Shape::kBox, pose_yaw(at(cabin, 1.4), car_yaw), Eigen::Vector3d(1.2, 0.8, 0.3), r));
  }
}

void build_urban(Scene& scene, const UrbanOptions& o, uint64_t seed) {
  World& w = scene.world;
  SequenceRng rng(seed, Stream::kWorld);
  const double pitch = o.block_size + o.street_width;
  w.add(Plane{Eigen::Vector3d::UnitZ(), 0.0, 0.25F});
  for (int j = -1; j <= o.blocks_y; ++j) {
    for (int i = -1; i <= o.blocks_x; ++i) {
      const Eigen::Vector2d lo(i * pitch + 0.5 * o.street_width, j * pitch + 0.5 * o.street_width);
      const double b = o.block_size;
      const Eigen::Vector2d centre = lo + Eigen::Vector2d(0.5 * b, 0.5 * b);
      w.add(Primitive(Shape::kBox, Pose(Eigen::Quaterniond::Identity(), at(centre, 0.5 * kKerb)),
                      Eigen::Vector3d(0.5 * b, 0.5 * b, 0.5 * kKerb), 0.35F));
      // The four kerbs, counter-clockwise, each with the street on its outer side.
      const Side sides[4] = {{lo, {1, 0}, {0, -1}, b},
                             {lo + Eigen::Vector2d(b, 0), {0, 1}, {1, 0}, b},
                             {lo + Eigen::Vector2d(b, b), {-1, 0}, {0, 1}, b},
                             {lo + Eigen::Vector2d(0, b), {0, -1}, {-1, 0}, b}};
      for (const Side& s : sides) {
        add_buildings(w, s, o, rng);
        add_poles(w, s, o, rng);
        add_cars(w, s, o, rng);
      }
    }
  }
  const double X = o.blocks_x * pitch, Y = o.blocks_y * pitch;
  scene.route.route = {{0.0, 0.0}, {X, 0.0}, {X, Y}, {0.0, Y}};
  scene.route.route_closed = true;
}

/// Distance from p to the closed polyline `loop`.
double distance_to_loop(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& loop) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < loop.size(); ++i) {
    const Eigen::Vector2d a = loop[i], b = loop[(i + 1) % loop.size()];
    const double f = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - (a + f * (b - a))).norm());
  }
  return best;
}

Heightfield forest_ground(const ForestOptions& o, SequenceRng& rng) {
  // (share of the amplitude, wavelength range in m) of each wave.
  const double spec[5][3] = {{0.6, 35, 60}, {0.4, 35, 60}, {0.2, 10, 16}, {0.2, 10, 16}, {0.08, 3, 5}};
  std::vector<Wave> waves;
  for (const auto& s : spec) {
    const double k = 2.0 * std::numbers::pi / rng.uniform(s[1], s[2]);
    const double dir = rng.uniform(0.0, 2.0 * std::numbers::pi);
    waves.push_back({s[0] * o.ground_amplitude, k * std::cos(dir), k * std::sin(dir),
                     rng.uniform(0.0, 2.0 * std::numbers::pi)});
  }
  return Heightfield(0.0, waves, 0.2F);
}

void add_tree(World& w, const Heightfield& g, const Eigen::Vector2d& xy, double trunk_r, SequenceRng& rng) {
  const double rx = rng.uniform(1.0, 2.5), ry = rx * rng.uniform(0.8, 1.2), rz = rng.uniform(1.5, 3.0);
  // The crown's lowest point stays 3 m above the ground so walkers pass under it.
  const double height = std::max(rng.uniform(4.0, 12.0), 3.0 + 0.7 * rz);
  const double ground = g.height(xy.x(), xy.y());
  const double buried = 0.5;
  const double half = 0.5 * (height + buried);
  w.add(Primitive(Shape::kCylinder, Pose(Eigen::Quaterniond::Identity(), at(xy, ground - buried + half)),
                  Eigen::Vector3d(trunk_r, trunk_r, half), reflect(rng.uniform(0.2, 0.4))));
  w.add(Primitive(Shape::kEllipsoid, pose_yaw(at(xy, ground + height + 0.3 * rz), rng.uniform(0.0, 3.2)),
                  Eigen::Vector3d(rx, ry, rz), reflect(rng.uniform(0.1, 0.3))));
}

void build_forest(Scene& scene, const ForestOptions& o, uint64_t seed) {
  World& w = scene.world;
  SequenceRng rng(seed, Stream::kWorld);
  const Heightfield ground = forest_ground(o, rng);
  w.set_ground(ground);
  std::vector<Eigen::Vector2d> loop;
  const double p1 = rng.uniform(0.0, 6.3), p2 = rng.uniform(0.0, 6.3);
  for (int k = 0; k < 72; ++k) {
    const double th = 2.0 * std::numbers::pi * k / 72.0;
    const double r = o.route_radius * (1.0 + 0.12 * std::sin(2.0 * th + p1) + 0.08 * std::sin(3.0 * th + p2));
    loop.emplace_back(r * std::cos(th), r * std::sin(th));
  }
  auto random_point = [&] {
    const double r = o.radius * std::sqrt(rng.uniform()), th = rng.uniform(0.0, 2.0 * std::numbers::pi);
    return Eigen::Vector2d(r * std::cos(th), r * std::sin(th));
  };
  const double area = std::numbers::pi * o.radius * o.radius;
  std::vector<Eigen::Vector2d> trunks;
  const auto n_trees = static_cast<size_t>(o.tree_density * area);
  for (size_t attempt = 0; trunks.size() < n_trees && attempt < 20 * n_trees; ++attempt) {
    const Eigen::Vector2d xy = random_point();
    const double trunk_r = rng.uniform(0.08, 0.35);
    if (distance_to_loop(xy, loop) < o.clearance + trunk_r) continue;
    bool crowded = false;
    for (const auto& t : trunks) crowded = crowded || (t - xy).norm() < 1.2;
    if (crowded) continue;
    trunks.push_back(xy);
    add_tree(w, ground, xy, trunk_r, rng);
  }
  const auto n_rocks = static_cast<size_t>(o.rock_density * area);
  for (size_t i = 0; i < n_rocks; ++i) {
    const Eigen::Vector2d xy = random_point();
    const double rx = rng.uniform(0.2, 0.8);
    const Eigen::Vector3d radii(rx, rx * rng.uniform(0.6, 1.0), rx * rng.uniform(0.4, 0.7));
    if (distance_to_loop(xy, loop) < o.clearance + rx) continue;
    const Eigen::Quaterniond q = quaternion_from_ypr(rng.uniform(0.0, 6.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
    w.add(Primitive(Shape::kEllipsoid, Pose(q, at(xy, ground.height(xy.x(), xy.y()) - 0.3 * radii.z())), radii,
                    reflect(rng.uniform(0.3, 0.5))));
  }
  scene.route.route = loop;
  scene.route.route_closed = true;
}

void build_corridor(Scene& scene, const CorridorOptions& o, double reach, double sensor_range) {
  World& w = scene.world;
  const double ahead = o.length > 0.0 ? o.length : reach + sensor_range + 10.0;
  const double behind = sensor_range + 10.0;
  const double t = 0.1;  // half thickness of walls
  const double cx = 0.5 * (ahead - behind), half_len = 0.5 * (ahead + behind) + 2 * t;
  const double hw = 0.5 * o.width;
  w.add(Plane{Eigen::Vector3d::UnitZ(), 0.0, 0.3F});
  auto box = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& h, float r) {
    w.add(Primitive(Shape::kBox, Pose(Eigen::Quaterniond::Identity(), c), h, r));
  };
  box({cx, -hw - t, 0.5 * o.height}, {half_len, t, 0.5 * o.height}, 0.5F);
  box({cx, hw + t, 0.5 * o.height}, {half_len, t, 0.5 * o.height}, 0.5F);
  box({cx, 0.0, o.height + t}, {half_len, hw + 2 * t, t}, 0.6F);
  box({ahead + t, 0.0, 0.5 * o.height}, {t, hw, 0.5 * o.height}, 0.5F);
  box({-behind - t, 0.0, 0.5 * o.height}, {t, hw, 0.5 * o.height}, 0.5F);
  if (o.door_spacing > 0.0) {
    // Door frames on alternating walls from one spacing ahead of the start (and behind it, in sight).
    const int first = -static_cast<int>(std::floor(behind / o.door_spacing));
    const int last = static_cast<int>(std::floor(ahead / o.door_spacing));
    const double hj = 0.5 * o.jamb_depth, door_h = std::min(2.1, o.height - 0.1);
    for (int k = first; k <= last; ++k) {
      if (k == 0) continue;
      const double x = k * o.door_spacing;
      const double side = (k % 2 == 0) ? 1.0 : -1.0;
      const double y = side * (hw - hj);
      for (const double edge : {-0.5, 0.5}) {
        const double xj = x + edge * (o.door_width + o.jamb_width);
        box({xj, y, 0.5 * door_h}, {0.5 * o.jamb_width, hj, 0.5 * door_h}, 0.7F);
      }
      if (o.lights) box({x, 0.0, o.height - 0.02}, {0.3, 0.1, 0.02}, 0.9F);
    }
  }
  scene.route.route = {{0.0, 0.0}, {std::max(ahead - 5.0, 1.0), 0.0}};
  scene.route.route_closed = false;
}

Primitive user_primitive(const PrimitiveOptions& p) {
  const Eigen::Vector3d c(p.center[0], p.center[1], p.center[2]);
  const Eigen::Quaterniond q = quaternion_from_ypr(p.rpy_deg[2] * kDeg, p.rpy_deg[1] * kDeg, p.rpy_deg[0] * kDeg);
  const auto shape = static_cast<Shape>(static_cast<int>(p.shape));
  return Primitive(shape, Pose(q, c), Eigen::Vector3d(p.size[0], p.size[1], p.size[2]), reflect(p.reflectivity));
}

}  // namespace

void UrbanOptions::describe(FieldVisitor& v) {
  v.field("blocks_x", blocks_x, Range::closed(1, 20), "blocks inside the loop along x");
  v.field("blocks_y", blocks_y, Range::closed(1, 20), "blocks inside the loop along y");
  v.field("block_size", block_size, Range::closed(10.0, 500.0), "m, edge of a block");
  v.field("street_width", street_width, Range::closed(6.0, 60.0), "m, kerb to kerb");
  v.field("building_height_min", building_height_min, Range::closed(2.0, 200.0), "m");
  v.field("building_height_max", building_height_max, Range::closed(2.0, 200.0), "m");
  v.field("gap_probability", gap_probability, Range::closed(0.0, 1.0), "chance of an alley instead of a building");
  v.field("pole_spacing", pole_spacing, Range::closed(0.0, 500.0), "m between poles along a kerb (0 = none)");
  v.field("car_probability", car_probability, Range::closed(0.0, 1.0), "chance a 6 m parking slot holds a car");
}

Status UrbanOptions::validate() const {
  if (building_height_min > building_height_max) {
    return make_error(ErrorCode::kInvalidArgument, "building_height_min must not exceed building_height_max");
  }
  return ok_status();
}

void ForestOptions::describe(FieldVisitor& v) {
  v.field("radius", radius, Range::closed(5.0, 1000.0), "m, trees and rocks within this distance of the origin");
  v.field("route_radius", route_radius, Range::closed(2.0, 500.0), "m, mean radius of the walking loop");
  v.field("tree_density", tree_density, Range::closed(0.0, 1.0), "trees per m^2");
  v.field("rock_density", rock_density, Range::closed(0.0, 1.0), "rocks per m^2");
  v.field("clearance", clearance, Range::closed(0.5, 20.0), "m kept free on either side of the route");
  v.field("ground_amplitude", ground_amplitude, Range::closed(0.0, 10.0), "m, size of the ground's hills");
}

void CorridorOptions::describe(FieldVisitor& v) {
  v.field("width", width, Range::closed(0.8, 50.0), "m wall to wall");
  v.field("height", height, Range::closed(1.8, 50.0), "m floor to ceiling");
  v.field("length", length, Range::closed(0.0, 100000.0), "m ahead of the start; 0 = no end wall ever in range");
  v.field("door_spacing", door_spacing, Range::closed(0.0, 1000.0),
          "m between doors along x, on alternating walls (0 = no doors: featureless)");
  v.field("door_width", door_width, Range::closed(0.3, 5.0), "m, the opening between a door's two jambs");
  v.field("jamb_depth", jamb_depth, Range::closed(0.005, 1.0), "m a jamb protrudes from its wall");
  v.field("jamb_width", jamb_width, Range::closed(0.01, 1.0), "m, a jamb's extent along the corridor");
  v.field("lights", lights, "a ceiling light (0.6 x 0.2 m, 4 cm deep) above every door");
}

void PrimitiveOptions::describe(FieldVisitor& v) {
  v.choice_enum("shape", shape, {"box", "cylinder", "ellipsoid", "plane"}, "kind of surface");
  v.numbers("center", center, 3, "m, world frame");
  v.numbers("size", size, 3, "box: half extents; cylinder: radius, unused, half height; ellipsoid: radii (m)");
  v.numbers("rpy_deg", rpy_deg, 3, "roll, pitch, yaw in degrees: R = Rz(yaw) Ry(pitch) Rx(roll)");
  v.field("reflectivity", reflectivity, Range::closed(0.0, 1.0), "0..1, scales the intensity");
}

void WorldOptions::describe(FieldVisitor& v) {
  v.choice_enum("kind", kind, {"urban", "forest", "corridor", "empty"}, "which world to build");
  v.group("urban", urban, "streets and blocks (kind urban)");
  v.group("forest", forest, "trees, rocks, uneven ground (kind forest)");
  v.group("corridor", corridor, "a long featureless corridor along x (kind corridor)");
  v.field("ground_plane", ground_plane, "kind empty: a ground plane at z = 0");
  v.list("primitives", primitives, "extra surfaces, added to any kind");
}

Result<std::unique_ptr<Scene>> make_scene(const WorldOptions& options, double reach, double sensor_range,
                                          uint64_t seed) {
  auto scene = std::make_unique<Scene>();
  switch (options.kind) {
    case WorldKind::kUrban: build_urban(*scene, options.urban, seed); break;
    case WorldKind::kForest: build_forest(*scene, options.forest, seed); break;
    case WorldKind::kCorridor: build_corridor(*scene, options.corridor, reach, sensor_range); break;
    case WorldKind::kEmpty:
      if (options.ground_plane) scene->world.add(Plane{Eigen::Vector3d::UnitZ(), 0.0, 0.3F});
      scene->route.route = {{0.0, 0.0}, {20.0, 0.0}, {20.0, 20.0}, {0.0, 20.0}};
      break;
  }
  for (size_t i = 0; i < options.primitives.size(); ++i) {
    const PrimitiveOptions& p = options.primitives[i];
    if (p.shape == PrimitiveShape::kPlane) {
      const Eigen::Vector3d n =
          quaternion_from_ypr(p.rpy_deg[2] * kDeg, p.rpy_deg[1] * kDeg, p.rpy_deg[0] * kDeg) * Eigen::Vector3d::UnitZ();
      scene->world.add(Plane{n, n.dot(Eigen::Vector3d(p.center[0], p.center[1], p.center[2])), reflect(p.reflectivity)});
      continue;
    }
    if (p.size[0] <= 0.0 || p.size[2] <= 0.0 || (p.shape != PrimitiveShape::kCylinder && p.size[1] <= 0.0)) {
      return make_error(ErrorCode::kInvalidArgument,
                        "world.primitives." + std::to_string(i) + ".size: every used size must be positive");
    }
    scene->world.add(user_primitive(p));
  }
  scene->world.build();
  const World* world = &scene->world;
  scene->route.ground_height = [world](double x, double y) { return world->ground_height(x, y); };
  return scene;
}

}  // namespace slict::sim
