#include "slict/sim/motion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "slict/sim/random.hpp"

namespace slict::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

enum Channel { kLateral = 0, kVertical = 1, kYaw = 2, kPitch = 3, kRoll = 4, kChannels = 5 };

struct Oscillation {
  Channel channel;
  double amplitude;  // m or rad
  double frequency;  // Hz
  double phase = 0;  // rad
};

/// How a platform moves; the numbers are typical of each (a sedan, a walking person, a small drone).
struct Profile {
  double speed, height, lateral, longitudinal, corner;
  double knot;                  // s between spline control points (resolves the fastest oscillation)
  double roll_per_lateral = 0;  // rad per m/s^2 of lateral acceleration (body leans out of turns)
  double pitch_per_longitudinal = 0;  // rad per m/s^2 (nose up when accelerating)
  bool follows_ground_slope = false;
  bool sway_scales_with_speed = true;
  std::vector<Oscillation> terms;
};

Profile base_profile(Platform platform) {
  switch (platform) {
    case Platform::kCar:
      return {10.0, 1.8, 2.5, 1.5, 10.0, 0.1, 0.6 * kDeg, 0.5 * kDeg, true, true,
              {{kVertical, 0.01, 1.3}, {kPitch, 0.3 * kDeg, 1.3}, {kRoll, 0.3 * kDeg, 1.1}, {kYaw, 0.2 * kDeg, 0.7}}};
    case Platform::kHandheld:
      return {1.5, 1.4, 0.8, 0.5, 1.5, 0.05, 0.0, 0.0, false, true,
              {{kVertical, 0.02, 1.8},
               {kLateral, 0.025, 0.9},
               {kYaw, 4.0 * kDeg, 0.9},
               {kYaw, 8.0 * kDeg, 0.12},
               {kPitch, 2.0 * kDeg, 1.8},
               {kPitch, 3.0 * kDeg, 0.15},
               {kRoll, 2.5 * kDeg, 0.9}}};
    case Platform::kDrone:
      return {2.5, 3.0, 2.5, 1.5, 4.0, 0.05, 0.0, 0.0, false, false,
              {{kYaw, 50.0 * kDeg, 0.35},
               {kYaw, 25.0 * kDeg, 0.8},
               {kPitch, 25.0 * kDeg, 0.5},
               {kRoll, 30.0 * kDeg, 0.45},
               {kRoll, 10.0 * kDeg, 1.1},
               {kVertical, 0.5, 0.2},
               {kLateral, 0.5, 0.3}}};
  }
  return base_profile(Platform::kCar);
}

/// The platform's profile with the options' overrides, and seeded phases and frequency jitter (+-15 %).
Profile make_profile(const TrajectoryOptions& o, uint64_t seed) {
  Profile p = base_profile(o.platform);
  if (o.speed > 0) p.speed = o.speed;
  if (o.height > 0) p.height = o.height;
  if (o.lateral_accel > 0) p.lateral = o.lateral_accel;
  if (o.longitudinal_accel > 0) p.longitudinal = o.longitudinal_accel;
  if (o.corner_radius > 0) p.corner = o.corner_radius;
  SequenceRng rng(seed, Stream::kTrajectory);
  for (Oscillation& term : p.terms) {
    term.frequency *= rng.uniform(0.85, 1.15);
    term.phase = rng.uniform(0.0, 2.0 * std::numbers::pi);
    term.amplitude *= o.motion_scale;
  }
  return p;
}

/// 6 x^5 - 15 x^4 + 10 x^3 on [0, 1]: a C2 ramp from 0 to 1.
double smoother_step(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
}

std::array<double, kChannels> oscillations(const Profile& p, double t) {
  std::array<double, kChannels> sum{};
  for (const Oscillation& term : p.terms) {
    sum[static_cast<size_t>(term.channel)] +=
        term.amplitude * std::sin(2.0 * std::numbers::pi * term.frequency * t + term.phase);
  }
  return sum;
}

Result<std::vector<Eigen::Vector2d>> route_of(const TrajectoryOptions& o, const RouteContext& context, bool& closed) {
  closed = context.route_closed;
  if (o.waypoints.empty()) return context.route;
  if (o.waypoints.size() % 2 != 0 || o.waypoints.size() < 4) {
    return make_error(ErrorCode::kInvalidArgument, "trajectory.waypoints: needs pairs x, y of at least 2 points, got " +
                                                       std::to_string(o.waypoints.size()) + " numbers");
  }
  closed = o.closed;
  std::vector<Eigen::Vector2d> w;
  for (size_t i = 0; i + 1 < o.waypoints.size(); i += 2) w.emplace_back(o.waypoints[i], o.waypoints[i + 1]);
  return w;
}

/// The route moved `offset` m to its right: every segment shifted along its right normal, the
/// vertices at the mitre p + d (n1 + n2) / (1 + n1 . n2). Shifting the route (not the samples) keeps
/// the speed limits true on the shifted path.
std::vector<Eigen::Vector2d> offset_route(const std::vector<Eigen::Vector2d>& w, bool closed, double offset) {
  const size_t n = w.size();
  if (offset == 0.0 || n < 2) return w;
  auto right = [&](size_t a, size_t b) {
    const Eigen::Vector2d u = (w[b] - w[a]).normalized();
    return Eigen::Vector2d(u.y(), -u.x());
  };
  std::vector<Eigen::Vector2d> out(n);
  for (size_t i = 0; i < n; ++i) {
    const bool has_prev = closed || i > 0, has_next = closed || i + 1 < n;
    const Eigen::Vector2d n1 = has_prev ? right((i + n - 1) % n, i) : right(i, (i + 1) % n);
    const Eigen::Vector2d n2 = has_next ? right(i, (i + 1) % n) : n1;
    const double denom = 1.0 + n1.dot(n2);
    const Eigen::Vector2d shift = denom > 1e-6 ? Eigen::Vector2d(offset * (n1 + n2) / denom) : Eigen::Vector2d(offset * n1);
    out[i] = w[i] + shift;
  }
  return out;
}

/// One control point: position, yaw, pitch, roll at time t (s since the sequence start).
Eigen::Matrix<double, 6, 1> control_point(const Profile& prof, const TrajectoryOptions& o, const Path& path,
                                          const SpeedProfile& speed, const RouteContext& ctx, double t) {
  const double still = o.still_time.seconds();
  const PathSample ps = path.at(speed.arc_length(t));
  const double v = speed.speed(t);
  const double dv = (speed.speed(t + 0.05) - speed.speed(t - 0.05)) / 0.1;
  double activity = smoother_step((t - still) / 2.0);
  if (prof.sway_scales_with_speed) activity *= std::min(1.0, v / prof.speed);
  const auto osc = oscillations(prof, t);
  auto wobble = [&](Channel c) { return activity * osc[static_cast<size_t>(c)]; };

  const Eigen::Vector2d left(-std::sin(ps.heading), std::cos(ps.heading));
  const Eigen::Vector2d xy = ps.xy + wobble(kLateral) * left;
  const double ground = ctx.ground_height(xy.x(), xy.y());
  double pitch = -prof.pitch_per_longitudinal * dv + wobble(kPitch);
  double roll = prof.roll_per_lateral * v * v * ps.curvature + wobble(kRoll);
  if (prof.follows_ground_slope) {
    const Eigen::Vector2d fwd(std::cos(ps.heading), std::sin(ps.heading));
    const double e = 0.5;
    const double dz_fwd = (ctx.ground_height(xy.x() + e * fwd.x(), xy.y() + e * fwd.y()) -
                           ctx.ground_height(xy.x() - e * fwd.x(), xy.y() - e * fwd.y())) / (2 * e);
    const double dz_left = (ctx.ground_height(xy.x() + e * left.x(), xy.y() + e * left.y()) -
                            ctx.ground_height(xy.x() - e * left.x(), xy.y() - e * left.y())) / (2 * e);
    pitch -= std::atan(dz_fwd);
    roll += std::atan(dz_left);
  }
  Eigen::Matrix<double, 6, 1> c;
  c << xy.x(), xy.y(), ground + prof.height + wobble(kVertical), ps.heading + wobble(kYaw), pitch, roll;
  return c;
}

}  // namespace

void TrajectoryOptions::describe(FieldVisitor& v) {
  v.choice_enum("platform", platform, {"car", "handheld", "drone"}, "how the body moves");
  v.field("speed", speed, Range::closed(0.0, 50.0), "m/s cruise speed; 0 = the platform's default");
  v.field("height", height, Range::closed(0.0, 100.0), "m of the body above the ground; 0 = default");
  v.field("still_time", still_time, Range::closed(0.0, 60.0), "seconds at rest at the start");
  v.field("lateral_accel", lateral_accel, Range::closed(0.0, 20.0), "m/s^2 limit in turns; 0 = default");
  v.field("longitudinal_accel", longitudinal_accel, Range::closed(0.0, 20.0), "m/s^2 limit; 0 = default");
  v.field("corner_radius", corner_radius, Range::closed(0.0, 100.0), "m fillet radius at waypoints; 0 = default");
  v.field("motion_scale", motion_scale, Range::closed(0.0, 3.0), "scale of sway, bob, vibration and drone rotations");
  v.field("lane_offset", lane_offset, Range::closed(-20.0, 20.0), "m to the right of the route");
  v.numbers("waypoints", waypoints, 0, "x0, y0, x1, y1, ... (m, world frame); empty = the world's route");
  v.field("closed", closed, "waypoints form a loop");
  v.field("start_offset", start_offset, Range::closed(-100000.0, 100000.0),
          "m along a closed route where the motion starts (negative: back from the route's start)");
}

Status TrajectoryOptions::validate() const {
  if (!waypoints.empty() && (waypoints.size() % 2 != 0 || waypoints.size() < 4)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "waypoints: needs x, y pairs of at least 2 points, got " + std::to_string(waypoints.size()) +
                          " numbers");
  }
  return ok_status();
}

double cruise_speed(const TrajectoryOptions& options) {
  return options.speed > 0.0 ? options.speed : base_profile(options.platform).speed;
}

Result<Trajectory> make_trajectory(const TrajectoryOptions& options, const RouteContext& context, Time start,
                                   Duration duration, uint64_t seed, Duration margin) {
  const Profile prof = make_profile(options, seed);
  bool closed = true;
  SLICT_ASSIGN_OR_RETURN(const std::vector<Eigen::Vector2d> route, route_of(options, context, closed));
  SLICT_ASSIGN_OR_RETURN(Path path,
                         Path::from_waypoints(offset_route(route, closed, options.lane_offset), closed, prof.corner));
  if (options.start_offset != 0.0) {
    auto shifted = path.starting_at(options.start_offset);
    if (!shifted.ok()) return shifted.error().wrap("trajectory.start_offset");
    path = std::move(*shifted);
  }
  const double m = margin.seconds();
  const double total = duration.seconds();
  const SpeedProfile speed(path, options.still_time.seconds(), total + 2.0 * m, prof.speed, prof.lateral,
                           prof.longitudinal);
  // Spline time 0 = sequence start; it covers [-m, total + m].
  const double h = prof.knot;
  const double t_origin = -m - 5.0 * h;
  const auto n = static_cast<Eigen::Index>(std::ceil((total + m - t_origin) / h)) + 1;
  Trajectory::Spline::Control control(6, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    // Control point i shapes the curve around t_origin + (i + 3) h (bspline.hpp).
    const double t = t_origin + (static_cast<double>(i) + 3.0) * h;
    control.col(i) = control_point(prof, options, path, speed, context, t);
  }
  return Trajectory(start, Trajectory::Spline(t_origin, h, std::move(control)));
}

}  // namespace slict::sim
