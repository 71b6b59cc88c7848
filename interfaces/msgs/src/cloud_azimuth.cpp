// Per-point times from azimuth for spinning lidars without a time field (cloud_decode.hpp,
// AzimuthTiming). dt = (angle swept since the sweep start) / (2 pi) * sweep_period.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "slict/msgs/cloud_decode.hpp"

namespace slict::msgs {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// Wraps to [0, 2 pi).
double wrap_turn(double a) {
  double w = std::fmod(a, kTwoPi);
  if (w < 0) w += kTwoPi;
  return w >= kTwoPi ? 0.0 : w;
}

int32_t to_dt(double angle, int64_t period_ns) {
  const double dt = angle / kTwoPi * static_cast<double>(period_ns);
  return static_cast<int32_t>(std::clamp<double>(std::round(dt), 0.0, static_cast<double>(period_ns)));
}

/// Seam state of one ring (or one run of points without rings), LOAM-style.
struct RunState {
  bool half_passed = false;
  double previous = -1.0;  // raw swept angle of the previous point, -1 before the first
};

/// Swept angle of a point in firing order, corrected for the seam (may leave [0, 2 pi): clamped later).
double seam_corrected(double swept, RunState& state) {
  double angle = swept;
  if (!state.half_passed) {
    if (swept > 1.5 * std::numbers::pi) {
      angle = swept - kTwoPi;  // just before the start azimuth: the very start of the sweep
    } else if (swept > std::numbers::pi) {
      state.half_passed = true;
    }
  } else if (swept < 0.5 * std::numbers::pi) {
    angle = swept + kTwoPi;  // past a full turn: the very end of the sweep
  }
  state.previous = swept;
  return angle;
}

bool has_azimuth(const Point& p) { return p.x != 0.0f || p.y != 0.0f; }

double azimuth(const Point& p) { return std::atan2(static_cast<double>(p.y), static_cast<double>(p.x)); }

void assign_fixed_cut(std::span<Point> points, double sign, double start, int64_t period_ns) {
  for (Point& p : points) {
    p.dt_ns = has_azimuth(p) ? to_dt(wrap_turn(sign * (azimuth(p) - start)), period_ns) : 0;
  }
}

void assign_firing_order(std::span<Point> points, double sign, int64_t period_ns) {
  const auto first = std::find_if(points.begin(), points.end(), has_azimuth);
  if (first == points.end()) {
    for (Point& p : points) p.dt_ns = 0;
    return;
  }
  const double start = azimuth(*first);
  std::vector<RunState> rings;
  RunState unringed;
  for (Point& p : points) {
    if (!has_azimuth(p)) {
      p.dt_ns = 0;
      continue;
    }
    const double swept = wrap_turn(sign * (azimuth(p) - start));
    RunState* state = &unringed;
    if (p.ring != Point::kNoRing) {
      if (rings.size() <= p.ring) rings.resize(size_t{p.ring} + 1);
      state = &rings[p.ring];
    } else if (unringed.previous >= 0 && swept < unringed.previous - std::numbers::pi) {
      unringed.half_passed = false;  // a new ring run in ring-major order (KITTI-like storage)
    }
    p.dt_ns = to_dt(seam_corrected(swept, *state), period_ns);
  }
}

}  // namespace

void assign_azimuth_times(std::span<Point> points, const AzimuthTiming& timing) {
  const double sign = timing.direction == SpinDirection::kClockwise ? -1.0 : 1.0;
  const int64_t period_ns = std::clamp<int64_t>(timing.sweep_period.ns(), 0, std::numeric_limits<int32_t>::max());
  if (timing.first_point_starts_sweep) {
    assign_firing_order(points, sign, period_ns);
  } else {
    assign_fixed_cut(points, sign, timing.start_azimuth, period_ns);
  }
}

}  // namespace slict::msgs
