#include "slict/eval/plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unordered_map>

namespace slict::eval {
namespace {

constexpr Rgb kReferenceColor{110, 110, 110};
constexpr int kPanelWidth = 470, kPanelHeight = 400;

Series reference_top_view(const Evaluation& ev) {
  Series s{"reference", kReferenceColor, SeriesStyle::kLine, 1.5, true, 0, {}, {}};
  for (const StampedPose& sp : ev.ref_all) s.points.emplace_back(sp.pose.p.x(), sp.pose.p.y());
  return s;
}

/// The aligned estimate at the associated poses, coloured by their ATE translation error.
Series estimate_top_view(const NamedEvaluation& e) {
  const Evaluation& ev = *e.evaluation;
  Series s{e.name, {}, SeriesStyle::kLine, 2.0, false, 0, {}, {}};
  for (size_t i = 0; i < ev.est_aligned.size() && i < ev.ate.translation_errors_m.size(); ++i) {
    s.points.emplace_back(ev.est_aligned[i].p.x(), ev.est_aligned[i].p.y());
    s.values.push_back(ev.ate.translation_errors_m[i]);
  }
  return s;
}

Time first_stamp(const std::vector<NamedEvaluation>& evaluations) {
  Time t0 = Time::from_ns(std::numeric_limits<int64_t>::max());
  for (const NamedEvaluation& e : evaluations) {
    if (!e.evaluation->stamps.empty()) t0 = std::min(t0, e.evaluation->stamps.front());
  }
  return t0;
}

/// value(ev, i) over time, one line per estimate.
template <typename Value>
Panel over_time(const std::vector<NamedEvaluation>& evaluations, const std::string& title, const std::string& y_label,
                bool from_zero, Value value) {
  Panel p;
  p.title = title;
  p.x_label = "time (s)";
  p.y_label = y_label;
  p.y_from_zero = from_zero;
  p.legend = evaluations.size() > 1;
  const Time t0 = first_stamp(evaluations);
  for (size_t k = 0; k < evaluations.size(); ++k) {
    const Evaluation& ev = *evaluations[k].evaluation;
    Series s{evaluations[k].name, estimate_color(k), SeriesStyle::kLine, 1.5, false, 0, {}, {}};
    for (size_t i = 0; i < ev.stamps.size() && i < ev.est_aligned.size(); ++i) {
      s.points.emplace_back((ev.stamps[i] - t0).seconds(), value(ev, i));
    }
    p.series.push_back(std::move(s));
  }
  return p;
}

Panel segment_panel(const std::vector<NamedEvaluation>& evaluations) {
  Panel p;
  p.title = "RPE per segment length";
  p.note = segment_lengths_note(*evaluations.front().evaluation);
  p.x_label = "segment length (m)";
  p.y_label = "translation error (%)";
  p.y_from_zero = true;
  p.legend = evaluations.size() > 1;
  for (size_t k = 0; k < evaluations.size(); ++k) {
    Series s{evaluations[k].name, estimate_color(k), SeriesStyle::kLineMarkers, 1.5, false, 0, {}, {}};
    for (const SegmentRpe& seg : evaluations[k].evaluation->rpe_segments.per_length) {
      if (seg.count > 0) s.points.emplace_back(seg.length_m, seg.translation_pct);
    }
    p.series.push_back(std::move(s));
  }
  return p;
}

double max_error(const std::vector<NamedEvaluation>& evaluations) {
  double hi = 0;
  for (const NamedEvaluation& e : evaluations) hi = std::max(hi, e.evaluation->ate.translation_m.max);
  return hi > 0 ? hi : 1e-3;
}

std::string fixed(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

}  // namespace

Rgb estimate_color(size_t k) {
  static constexpr std::array<Rgb, 9> kTab = {{{31, 119, 180},
                                               {255, 127, 14},
                                               {44, 160, 44},
                                               {214, 39, 40},
                                               {148, 103, 189},
                                               {140, 86, 75},
                                               {227, 119, 194},
                                               {188, 189, 34},
                                               {23, 190, 207}}};
  return kTab[k % kTab.size()];
}

std::string segment_lengths_note(const Evaluation& ev) {
  const std::vector<SegmentRpe>& per = ev.rpe_segments.per_length;
  const std::string range =
      per.empty() ? "none" : tick_label(per.front().length_m, 0) + "-" + tick_label(per.back().length_m, 0) + " m";
  switch (ev.segment_lengths) {
    case SegmentLengths::kKitti:
      return "KITTI segment lengths " + range;
    case SegmentLengths::kScaled:
      return "lengths " + range + " scaled to the " + fixed(ev.path_length_m, 0) + " m path (KITTI: 100-800 m)";
    case SegmentLengths::kGiven:
      break;
  }
  return "segment lengths " + range + " (given)";
}

Figure make_figure(const std::vector<NamedEvaluation>& evaluations) {
  Figure f;
  if (evaluations.empty()) return f;
  const ColorBar bar{"ATE translation (m)", 0, max_error(evaluations)};
  for (const NamedEvaluation& e : evaluations) {
    Panel top;
    top.title = evaluations.size() > 1 ? "Top view: " + e.name : "Top view";
    top.note = std::string("aligned ") + to_string(e.evaluation->options.align) + ", coloured by ATE";
    top.x_label = "x (m)";
    top.y_label = "y (m)";
    top.equal_aspect = true;
    top.legend = true;
    top.color_bar = bar;
    top.series = {reference_top_view(*e.evaluation), estimate_top_view(e)};
    f.panels.push_back(std::move(top));
  }
  f.panels.push_back(over_time(evaluations, "ATE translation error", "error (m)", true,
                               [](const Evaluation& ev, size_t i) { return ev.ate.translation_errors_m[i]; }));
  f.panels.push_back(segment_panel(evaluations));
  const char* axes[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    f.panels.push_back(over_time(
        evaluations, std::string("Error in ") + axes[a], std::string("reference - estimate ") + axes[a] + " (m)", false,
        [a](const Evaluation& ev, size_t i) { return (ev.ref[i].p - ev.est_aligned[i].p)[a]; }));
  }
  f.columns = static_cast<int>((f.panels.size() + 1) / 2);
  f.width = kPanelWidth * f.columns;
  f.height = 2 * kPanelHeight;
  return f;
}

Figure make_figure(const Evaluation& evaluation, const std::string& name) {
  return make_figure(std::vector<NamedEvaluation>{{name, &evaluation}});
}

namespace {

struct CellKey {
  int64_t x, y;
  bool operator==(const CellKey&) const = default;
};
struct CellHash {
  size_t operator()(const CellKey& k) const { return std::hash<int64_t>()(k.x * 73856093 ^ k.y * 19349663); }
};

/// The highest point of every cell of `size` m.
std::vector<Eigen::Vector3d> top_points(const std::vector<Eigen::Vector3d>& points, double size) {
  std::unordered_map<CellKey, Eigen::Vector3d, CellHash> cells;
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) continue;
    const CellKey key{static_cast<int64_t>(std::floor(p.x() / size)), static_cast<int64_t>(std::floor(p.y() / size))};
    auto [it, inserted] = cells.try_emplace(key, p);
    if (!inserted && p.z() > it->second.z()) it->second = p;
  }
  std::vector<Eigen::Vector3d> out;
  out.reserve(cells.size());
  for (const auto& [key, p] : cells) out.push_back(p);
  std::sort(out.begin(), out.end(), [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.z() < b.z(); });
  return out;  // lowest first: drawn under the higher ones
}

double percentile(const std::vector<Eigen::Vector3d>& sorted_by_z, double q) {
  if (sorted_by_z.empty()) return 0;
  const size_t i = static_cast<size_t>(std::lround(q * static_cast<double>(sorted_by_z.size() - 1)));
  return sorted_by_z[i].z();
}

}  // namespace

Figure make_map_figure(const MapPicture& m) {
  Figure f;
  f.width = m.width;
  f.height = m.height;
  Panel p;
  p.title = m.title;
  p.x_label = "x (m)";
  p.y_label = "y (m)";
  p.equal_aspect = true;
  p.legend = true;
  p.scale_bar = true;
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  for (const auto* set : {&m.points, &m.trajectory}) {
    for (const Eigen::Vector3d& q : *set) {
      if (!q.allFinite()) continue;
      x_lo = std::min(x_lo, q.x()), x_hi = std::max(x_hi, q.x()), y_lo = std::min(y_lo, q.y()),
      y_hi = std::max(y_hi, q.y());
    }
  }
  const double extent = x_lo <= x_hi ? std::max({x_hi - x_lo, y_hi - y_lo, 1e-3}) : 1.0;
  const double cell = 2.0 * extent / (0.8 * std::min(m.width, m.height));  // about 2 px
  const std::vector<Eigen::Vector3d> top = top_points(m.points, cell);
  const double z_lo = percentile(top, 0.02), z_hi = percentile(top, 0.98);
  p.color_bar = ColorBar{"height z (m)", z_lo, z_hi > z_lo ? z_hi : z_lo + 1.0};
  Series map{"map points", {}, SeriesStyle::kDots, 2.0, false, cell, {}, {}};
  for (const Eigen::Vector3d& q : top) {  // at the cell's centre, so that the squares tile
    map.points.emplace_back((std::floor(q.x() / cell) + 0.5) * cell, (std::floor(q.y() / cell) + 0.5) * cell);
    map.values.push_back(q.z());
  }
  // Loop edges under the trajectory, wider: a revisit's edge is short and lies on the path, where it shows
  // as a magenta halo around the red line.
  Series loops{"loop closures (" + std::to_string(m.loop_edges.size()) + ")",
               Rgb{255, 0, 255},
               SeriesStyle::kSegments,
               5.0,
               false,
               0,
               {},
               {}};
  for (const auto& [a, b] : m.loop_edges) {
    loops.points.emplace_back(a.x(), a.y());
    loops.points.emplace_back(b.x(), b.y());
  }
  Series path{"trajectory", Rgb{214, 39, 40}, SeriesStyle::kLine, 2.0, false, 0, {}, {}};
  for (const Eigen::Vector3d& q : m.trajectory) path.points.emplace_back(q.x(), q.y());
  p.series = {std::move(map), std::move(loops), std::move(path)};
  f.panels.push_back(std::move(p));
  return f;
}

}  // namespace slict::eval
