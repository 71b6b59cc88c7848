#include "slict/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace slict::eval {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kSegmentLengthTolerance = 1e-9;  // relative, so 1 m steps reach a 10 m segment

/// E = (T_ref_i^-1 T_ref_j)^-1 (T_est_i^-1 T_est_j).
Pose relative_error(const Pose& ref_i, const Pose& ref_j, const Pose& est_i, const Pose& est_j) {
  return (ref_i.inverse() * ref_j).inverse() * (est_i.inverse() * est_j);
}

double mean_of(const std::vector<double>& v) {
  double sum = 0;
  for (const double x : v) sum += x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

/// Cumulative reference path length at each pose.
std::vector<double> path_lengths(const std::vector<Pose>& ref) {
  std::vector<double> d(ref.size(), 0.0);
  for (size_t i = 1; i < ref.size(); ++i) d[i] = d[i - 1] + (ref[i].p - ref[i - 1].p).norm();
  return d;
}

AxisStats axis_stats(const std::vector<double>& e) {
  AxisStats s;
  double sq = 0;
  for (const double v : e) {
    sq += v * v;
    s.max_abs = std::max(s.max_abs, std::abs(v));
  }
  if (!e.empty()) s.rmse = std::sqrt(sq / static_cast<double>(e.size()));
  s.mean = mean_of(e);
  return s;
}

struct SegmentErrors {
  std::vector<double> translation_ratio;  // |t_E| / d_ij
  std::vector<double> rotation_deg_per_m;
};

SegmentErrors segment_errors(const std::vector<Pose>& ref, const std::vector<Pose>& est,
                             const std::vector<double>& dist, double length_m, size_t step) {
  SegmentErrors out;
  for (size_t i = 0; i < ref.size(); i += step) {
    const double target = dist[i] + length_m * (1.0 - kSegmentLengthTolerance);
    const auto it = std::lower_bound(dist.begin() + static_cast<std::ptrdiff_t>(i), dist.end(), target);
    if (it == dist.end()) break;  // dist is non-decreasing: later starts cannot reach either
    const size_t j = static_cast<size_t>(it - dist.begin());
    const double d_ij = dist[j] - dist[i];
    if (!(d_ij > 0)) continue;
    const Pose E = relative_error(ref[i], ref[j], est[i], est[j]);
    out.translation_ratio.push_back(E.p.norm() / d_ij);
    out.rotation_deg_per_m.push_back(rotation_angle_deg(E.R()) / d_ij);
  }
  return out;
}

}  // namespace

double rotation_angle_deg(const Eigen::Matrix3d& R) {
  // atan2 form: accurate near 0 and 180 degrees where acos((tr - 1) / 2) is not.
  const Eigen::Vector3d axis_sin(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * axis_sin.norm(), 0.5 * (R.trace() - 1.0)) * kRadToDeg;
}

Stats compute_stats(std::vector<double> values) {
  Stats s;
  s.count = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  s.min = values.front();
  s.max = values.back();
  s.median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  s.mean = mean_of(values);
  double sq = 0, var = 0;
  for (const double v : values) {
    sq += v * v;
    var += (v - s.mean) * (v - s.mean);
  }
  s.rmse = std::sqrt(sq / static_cast<double>(n));
  s.std = std::sqrt(var / static_cast<double>(n));
  return s;
}

AteResult compute_ate(const std::vector<Pose>& ref, const std::vector<Pose>& est) {
  AteResult r;
  std::vector<double> axis[3];
  for (size_t i = 0; i < ref.size() && i < est.size(); ++i) {
    const Eigen::Vector3d e = ref[i].p - est[i].p;
    r.translation_errors_m.push_back(e.norm());
    r.rotation_errors_deg.push_back(rotation_angle_deg(ref[i].R().transpose() * est[i].R()));
    for (int k = 0; k < 3; ++k) axis[k].push_back(e(k));
  }
  r.translation_m = compute_stats(r.translation_errors_m);
  r.rotation_deg = compute_stats(r.rotation_errors_deg);
  for (int k = 0; k < 3; ++k) r.axis_m[k] = axis_stats(axis[k]);
  return r;
}

FrameRpeResult compute_frame_rpe(const std::vector<Pose>& ref, const std::vector<Pose>& est, size_t delta) {
  FrameRpeResult r;
  r.delta = delta;
  std::vector<double> trans, rot;
  const size_t n = std::min(ref.size(), est.size());
  for (size_t i = 0; delta > 0 && i + delta < n; ++i) {
    const Pose E = relative_error(ref[i], ref[i + delta], est[i], est[i + delta]);
    trans.push_back(E.p.norm());
    rot.push_back(rotation_angle_deg(E.R()));
  }
  r.translation_m = compute_stats(std::move(trans));
  r.rotation_deg = compute_stats(std::move(rot));
  return r;
}

SegmentRpeResult compute_segment_rpe(const std::vector<Pose>& ref, const std::vector<Pose>& est,
                                     const std::vector<double>& lengths_m, size_t step) {
  SegmentRpeResult r;
  if (ref.size() != est.size() || ref.empty() || step == 0) {
    for (const double L : lengths_m) r.per_length.push_back({L, 0, 0, 0});
    return r;
  }
  const std::vector<double> dist = path_lengths(ref);
  std::vector<double> all_t, all_r;
  for (const double L : lengths_m) {
    const SegmentErrors e = segment_errors(ref, est, dist, L, step);
    r.per_length.push_back({L, e.translation_ratio.size(), 100.0 * mean_of(e.translation_ratio),
                            mean_of(e.rotation_deg_per_m)});
    all_t.insert(all_t.end(), e.translation_ratio.begin(), e.translation_ratio.end());
    all_r.insert(all_r.end(), e.rotation_deg_per_m.begin(), e.rotation_deg_per_m.end());
  }
  r.count = all_t.size();
  r.translation_pct = 100.0 * mean_of(all_t);
  r.rotation_deg_per_m = mean_of(all_r);
  return r;
}

}  // namespace slict::eval
