#include "slict/sim/path.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace slict::sim {
namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double wrap_angle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

/// A line or a fillet arc, sampled into `out`.
struct Builder {
  std::vector<PathSample>& out;
  double spacing;

  void push(const Eigen::Vector2d& xy, double heading, double curvature, double ds) {
    PathSample p;
    p.xy = xy;
    p.curvature = curvature;
    if (out.empty()) {
      p.s = 0.0;
      p.heading = heading;
    } else {
      p.s = out.back().s + ds;
      p.heading = out.back().heading + wrap_angle(heading - out.back().heading);
    }
    out.push_back(p);
  }
  void line(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const double len = (b - a).norm();
    if (len < 1e-9) return;
    const Eigen::Vector2d u = (b - a) / len;
    const double heading = std::atan2(u.y(), u.x());
    const int n = std::max(1, static_cast<int>(std::ceil(len / spacing)));
    if (out.empty()) push(a, heading, 0.0, 0.0);
    for (int i = 1; i <= n; ++i) push(a + (len * i / n) * u, heading, 0.0, len / n);
  }
  /// Arc from `a` with start heading h0, signed curvature k, turning by `angle` (signed).
  void arc(const Eigen::Vector2d& a, double h0, double radius, double angle) {
    const double len = radius * std::abs(angle);
    const int n = std::max(1, static_cast<int>(std::ceil(len / spacing)));
    const double sign = angle > 0 ? 1.0 : -1.0;
    const Eigen::Vector2d centre = a + sign * radius * Eigen::Vector2d(-std::sin(h0), std::cos(h0));
    if (out.empty()) push(a, h0, sign / radius, 0.0);
    for (int i = 1; i <= n; ++i) {
      const double h = h0 + angle * i / n;
      const Eigen::Vector2d p = centre - sign * radius * Eigen::Vector2d(-std::sin(h), std::cos(h));
      push(p, h, sign / radius, len / n);
    }
  }
};

}  // namespace

Result<Path> Path::from_waypoints(const std::vector<Eigen::Vector2d>& input, bool closed, double corner_radius,
                                  double spacing) {
  std::vector<Eigen::Vector2d> w;
  for (const auto& p : input) {
    if (w.empty() || (p - w.back()).norm() > 1e-6) w.push_back(p);
  }
  if (closed && w.size() > 1 && (w.front() - w.back()).norm() < 1e-6) w.pop_back();
  if (w.size() < 2) return make_error(ErrorCode::kInvalidArgument, "path: needs at least 2 distinct waypoints");
  if (closed && w.size() < 3) return make_error(ErrorCode::kInvalidArgument, "path: a closed path needs 3 waypoints");
  const size_t n = w.size();
  Path path;
  path.closed_ = closed;
  Builder b{path.samples_, spacing};
  // Corner i gets a fillet: tangent points a_i (incoming) and b_i (outgoing).
  struct Corner {
    Eigen::Vector2d a, b;
    double heading = 0, radius = 0, angle = 0;
  };
  auto corner = [&](size_t i) {
    const Eigen::Vector2d prev = w[(i + n - 1) % n], cur = w[i], next = w[(i + 1) % n];
    const Eigen::Vector2d u1 = (cur - prev).normalized(), u2 = (next - cur).normalized();
    Corner c;
    c.a = c.b = cur;
    c.heading = std::atan2(u1.y(), u1.x());
    c.angle = std::atan2(cross2(u1, u2), u1.dot(u2));
    if (std::abs(c.angle) < 1e-6) return c;
    // Tangent length R tan(|angle|/2), at most 45 % of either neighbouring segment.
    const double limit = 0.45 * std::min((cur - prev).norm(), (next - cur).norm());
    const double d = std::min(corner_radius * std::tan(0.5 * std::abs(c.angle)), limit);
    c.radius = d / std::tan(0.5 * std::abs(c.angle));
    c.a = cur - d * u1;
    c.b = cur + d * u2;
    return c;
  };
  std::vector<Corner> corners(n);
  for (size_t i = 0; i < n; ++i) {
    if (closed || (i > 0 && i + 1 < n)) corners[i] = corner(i);
    else corners[i].a = corners[i].b = w[i];
  }
  // A closed path starts midway along its first segment, so it begins and ends on a straight.
  const Eigen::Vector2d start = closed ? 0.5 * (corners[0].b + corners[1].a) : w[0];
  Eigen::Vector2d cursor = start;
  for (size_t k = 1; k <= (closed ? n : n - 1); ++k) {
    const size_t i = k % n;
    b.line(cursor, corners[i].a);
    if (corners[i].radius > 0.0) b.arc(corners[i].a, corners[i].heading, corners[i].radius, corners[i].angle);
    cursor = corners[i].b;
  }
  if (closed) b.line(cursor, start);
  return path;
}

PathSample Path::at(double s) const {
  const double len = length();
  double laps = 0.0;
  if (closed_ && len > 0.0) {
    laps = std::floor(s / len);
    s -= laps * len;
  }
  s = std::clamp(s, 0.0, len);
  auto it = std::upper_bound(samples_.begin(), samples_.end(), s,
                             [](double v, const PathSample& p) { return v < p.s; });
  const size_t hi = std::min(static_cast<size_t>(it - samples_.begin()), samples_.size() - 1);
  const size_t lo = hi == 0 ? 0 : hi - 1;
  const PathSample& a = samples_[lo];
  const PathSample& b = samples_[hi];
  const double f = b.s > a.s ? (s - a.s) / (b.s - a.s) : 0.0;
  PathSample out;
  out.s = s + laps * len;
  out.xy = a.xy + f * (b.xy - a.xy);
  const double lap_turn = samples_.back().heading - samples_.front().heading + wrap_angle(samples_.front().heading - samples_.back().heading);
  out.heading = a.heading + f * (b.heading - a.heading) + laps * lap_turn;
  out.curvature = f < 0.5 ? a.curvature : b.curvature;
  return out;
}

Result<Path> Path::starting_at(double s0, double spacing) const {
  if (!closed_) return make_error(ErrorCode::kInvalidArgument, "path: only a closed route can start elsewhere on it");
  const double len = length();
  const auto n = static_cast<size_t>(std::max(1.0, std::ceil(len / spacing)));
  Path out;
  out.closed_ = true;
  out.samples_.reserve(n + 1);
  for (size_t k = 0; k <= n; ++k) {
    const double s = len * static_cast<double>(k) / static_cast<double>(n);
    PathSample p = at(s0 + s);
    p.s = s;
    out.samples_.push_back(p);
  }
  return out;
}

SpeedProfile::SpeedProfile(const Path& path, double start, double duration, double cruise, double lateral,
                           double longitudinal) {
  // Enough arc length for the whole duration at cruise speed (several laps of a closed path).
  const double needed = cruise * std::max(duration - start, 0.0) + 10.0;
  const double total = path.closed() ? std::max(needed, path.length()) : path.length();
  const double ds = 0.25;
  const size_t n = static_cast<size_t>(std::ceil(total / ds)) + 1;
  std::vector<double> limit(n);
  s_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    s_[i] = std::min(total, static_cast<double>(i) * ds);
    const double k = std::abs(path.at(s_[i]).curvature);
    limit[i] = std::min(cruise, k > 1e-9 ? std::sqrt(lateral / k) : cruise);
  }
  v_ = limit;
  v_.front() = 0.0;
  if (!path.closed()) v_.back() = 0.0;
  for (size_t i = 1; i < n; ++i) {  // v^2 <= v_prev^2 + 2 a ds, forwards and backwards
    v_[i] = std::min(v_[i], std::sqrt(v_[i - 1] * v_[i - 1] + 2.0 * longitudinal * (s_[i] - s_[i - 1])));
  }
  for (size_t i = n - 1; i-- > 0;) {
    v_[i] = std::min(v_[i], std::sqrt(v_[i + 1] * v_[i + 1] + 2.0 * longitudinal * (s_[i + 1] - s_[i])));
  }
  t_.resize(n);
  t_[0] = start;
  for (size_t i = 1; i < n; ++i) {
    const double v_mean = 0.5 * (v_[i] + v_[i - 1]);
    t_[i] = t_[i - 1] + (v_mean > 1e-9 ? (s_[i] - s_[i - 1]) / v_mean : 0.0);
  }
}

double SpeedProfile::arc_length(double t) const {
  if (t <= t_.front()) return s_.front();
  if (t >= t_.back()) return s_.back();
  const size_t hi = static_cast<size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin());
  const size_t lo = hi - 1;
  // Constant acceleration within [lo, hi]: s = s_lo + v_lo dt + a dt^2 / 2.
  const double dt = t - t_[lo], span = t_[hi] - t_[lo];
  if (span <= 0.0) return s_[hi];
  const double a = (v_[hi] - v_[lo]) / span;
  return s_[lo] + v_[lo] * dt + 0.5 * a * dt * dt;
}

double SpeedProfile::speed(double t) const {
  if (t <= t_.front()) return v_.front();
  if (t >= t_.back()) return v_.back();
  const size_t hi = static_cast<size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin());
  const size_t lo = hi - 1;
  const double span = t_[hi] - t_[lo];
  return span > 0.0 ? v_[lo] + (v_[hi] - v_[lo]) * (t - t_[lo]) / span : v_[hi];
}

}  // namespace slict::sim
