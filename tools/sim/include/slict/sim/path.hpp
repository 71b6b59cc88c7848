#pragma once
// A ground route: waypoints in x-y joined by straight lines and circular fillets of a given radius,
// sampled densely by arc length, with a speed profile that respects lateral and longitudinal
// acceleration limits (so cars slow down in turns and start from rest).
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/status.hpp"

namespace slict::sim {

struct PathSample {
  double s = 0.0;          // arc length, m
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  double heading = 0.0;    // rad, unwrapped along the path
  double curvature = 0.0;  // 1/m, positive turning left
};

class Path {
 public:
  /// `closed` joins the last waypoint back to the first. Needs at least 2 distinct waypoints.
  static Result<Path> from_waypoints(const std::vector<Eigen::Vector2d>& waypoints, bool closed, double corner_radius,
                                     double spacing = 0.1);

  double length() const { return samples_.empty() ? 0.0 : samples_.back().s; }
  bool closed() const { return closed_; }
  /// At arc length s (wrapped for closed paths, clamped for open ones); heading keeps unwrapping
  /// across laps, so it stays continuous.
  PathSample at(double s) const;
  /// The same closed path started at arc length `s0` (wrapped; negative counts back from the start),
  /// resampled at `spacing`: a robot starting elsewhere on the same loop. Open paths are an error.
  Result<Path> starting_at(double s0, double spacing = 0.1) const;
  const std::vector<PathSample>& samples() const { return samples_; }

 private:
  std::vector<PathSample> samples_;
  bool closed_ = false;
};

/// Arc length as a function of time: still until `start`, then a speed limited by `cruise`,
/// sqrt(lateral / |curvature|) and the longitudinal acceleration, from rest; stops at the end of an
/// open path.
class SpeedProfile {
 public:
  SpeedProfile(const Path& path, double start, double duration, double cruise, double lateral, double longitudinal);
  double arc_length(double t) const;
  double speed(double t) const;

 private:
  std::vector<double> t_;  // time of sample i
  std::vector<double> s_;
  std::vector<double> v_;
};

}  // namespace slict::sim
