#pragma once
// The worlds slict simulates: urban streets (ground, facades, kerbs, poles, parked cars), an
// unstructured forest (trees as trunk cylinders and crown ellipsoids, rocks, uneven ground) and a long
// featureless corridor (a degenerate case), each with a default route, plus primitives a user lists.
#include <memory>
#include <vector>

#include "slict/interfaces/options.hpp"
#include "slict/sim/motion.hpp"
#include "slict/sim/world.hpp"

namespace slict::sim {

enum class WorldKind { kUrban = 0, kForest = 1, kCorridor = 2, kEmpty = 3 };

struct UrbanOptions final : Options {
  int blocks_x = 2;               // blocks inside the loop along x
  int blocks_y = 1;
  double block_size = 40.0;       // m, edge of a block
  double street_width = 14.0;     // m, kerb to kerb
  double building_height_min = 6.0;
  double building_height_max = 25.0;
  double gap_probability = 0.15;  // chance of an alley instead of a building
  double pole_spacing = 15.0;     // m along the kerbs (0 = none)
  double car_probability = 0.4;   // chance a parking slot (6 m) holds a car

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

struct ForestOptions final : Options {
  double radius = 45.0;           // m, trees and rocks within this distance of the origin
  double route_radius = 16.0;     // m, mean radius of the walking loop
  double tree_density = 0.06;     // trees per m^2
  double rock_density = 0.02;     // rocks per m^2
  double clearance = 1.8;         // m kept free on either side of the route
  double ground_amplitude = 0.6;  // m, largest hill of the ground

  void describe(FieldVisitor& v) override;
};

struct CorridorOptions final : Options {
  double width = 2.4;             // m wall to wall
  double height = 2.8;            // m floor to ceiling
  double length = 0.0;            // m ahead of the start; 0 = long enough that no end wall is ever in range
  // Doors (0 spacing: none, the featureless corridor): every door_spacing m along x, on alternating walls,
  // a door opening of door_width m framed by two jambs protruding jamb_depth m into the corridor
  // (jamb_width m along x each), and a ceiling light (0.6 x 0.2 m, 4 cm deep) above each door.
  double door_spacing = 0.0;      // m
  double door_width = 0.9;        // m
  double jamb_depth = 0.08;       // m
  double jamb_width = 0.1;        // m
  bool lights = true;

  void describe(FieldVisitor& v) override;
};

enum class PrimitiveShape { kBox = 0, kCylinder = 1, kEllipsoid = 2, kPlane = 3 };

/// A primitive a user adds. Box: half extents; cylinder: (radius, -, half height) about local z;
/// ellipsoid: radii; plane: `size` unused, its normal is local z through `center`.
struct PrimitiveOptions final : Options {
  PrimitiveShape shape = PrimitiveShape::kBox;
  std::vector<double> center = {0.0, 0.0, 0.0};
  std::vector<double> size = {1.0, 1.0, 1.0};
  std::vector<double> rpy_deg = {0.0, 0.0, 0.0};  // R = Rz(yaw) Ry(pitch) Rx(roll), given as roll pitch yaw
  double reflectivity = 0.5;

  void describe(FieldVisitor& v) override;
};

struct WorldOptions final : Options {
  WorldKind kind = WorldKind::kUrban;
  UrbanOptions urban;
  ForestOptions forest;
  CorridorOptions corridor;
  bool ground_plane = true;       // for kind empty: a plane at z = 0
  std::vector<PrimitiveOptions> primitives;

  void describe(FieldVisitor& v) override;
};

struct Scene {
  World world;
  RouteContext route;  // its ground_height refers to `world`: keep the Scene alive while using it
};

/// Builds the world (grid included) and its default route. `reach` is how far the route must go
/// (m; the corridor sizes itself from it) and `sensor_range` how far the sensors see.
Result<std::unique_ptr<Scene>> make_scene(const WorldOptions& options, double reach, double sensor_range,
                                          uint64_t seed);

}  // namespace slict::sim
