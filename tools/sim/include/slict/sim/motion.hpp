#pragma once
// Platform motion: a route followed like a car (5-15 m/s, smooth turns, body roll and pitch from the
// accelerations), a walking handheld rig (~1.5 m/s with step bob and sway) or a drone / aggressive
// handheld (fast rotations), turned into a C4 Trajectory of the body frame.
#include <functional>
#include <vector>

#include "slict/interfaces/options.hpp"
#include "slict/sim/path.hpp"
#include "slict/sim/trajectory.hpp"

namespace slict::sim {

enum class Platform { kCar = 0, kHandheld = 1, kDrone = 2 };

struct TrajectoryOptions final : Options {
  Platform platform = Platform::kCar;
  double speed = 0.0;                // m/s cruise; 0 = the platform's default (car 10, handheld 1.5, drone 2.5)
  double height = 0.0;               // m of the body above the ground; 0 = default (car 1.8, handheld 1.4, drone 3)
  Duration still_time = Duration::seconds(2.0);  // at rest from the start (lets odometry initialise)
  double lateral_accel = 0.0;        // m/s^2 limit in turns; 0 = default (car 2.5, handheld 0.8, drone 2.5)
  double longitudinal_accel = 0.0;   // m/s^2; 0 = default (car 1.5, handheld 0.5, drone 1.5)
  double corner_radius = 0.0;        // m fillet at waypoints; 0 = default (car 10, handheld 1.5, drone 4)
  double motion_scale = 1.0;         // scales sway, bob, vibration and the drone's rotations
  double lane_offset = 0.0;          // m to the right of the route
  std::vector<double> waypoints;     // x0, y0, x1, y1, ... in the world frame; empty = the world's route
  bool closed = true;                // for waypoints: join the last back to the first
  double start_offset = 0.0;         // m along a closed route where the motion starts (negative: back from its start)

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

/// The cruise speed in m/s: options.speed, or the platform's default when that is 0.
double cruise_speed(const TrajectoryOptions& options);

/// What the world offers the motion: its default route and the ground height under a point.
struct RouteContext {
  std::vector<Eigen::Vector2d> route;
  bool route_closed = true;
  std::function<double(double, double)> ground_height;
};

/// The body trajectory over [start - margin, start + duration + margin]; `start` is sequence time 0.
Result<Trajectory> make_trajectory(const TrajectoryOptions& options, const RouteContext& context, Time start,
                                   Duration duration, uint64_t seed, Duration margin = Duration::seconds(1.0));

}  // namespace slict::sim
