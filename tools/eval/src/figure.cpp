#include "slict/eval/figure.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>

#include "cairo_text.hpp"

namespace slict::eval {
namespace {

constexpr int kMaxFixedDecimals = 4;
constexpr double kPad = 10;  // cell border to the first text
constexpr double kTickLength = 5;
constexpr double kTitleSize = 14, kNoteSize = 11, kLabelSize = 12, kTickSize = 11, kLegendSize = 11;
constexpr double kColorBarWidth = 14;
constexpr double kLegendSwatch = 24;

using detail::TextMetrics;

/// Measures texts in the figures' font on a scratch surface.
class Measurer {
 public:
  Measurer()
      : surface_(cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1), cairo_surface_destroy),
        cr_(cairo_create(surface_.get()), cairo_destroy) {}
  TextMetrics operator()(const std::string& text, double size, bool bold = false) const {
    return detail::measure(cr_.get(), text, size, bold);
  }
  double height(double size) const {
    const TextMetrics m = (*this)("0", size);
    return m.ascent + m.descent;
  }

 private:
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface_;
  std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr_;
};

struct Bounds {
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -std::numeric_limits<double>::infinity();
  double y_lo = std::numeric_limits<double>::infinity(), y_hi = -std::numeric_limits<double>::infinity();
};

Bounds data_bounds(const Panel& panel) {
  Bounds b;
  for (const Series& s : panel.series) {
    for (const Eigen::Vector2d& p : s.points) {
      if (!p.allFinite()) continue;
      b.x_lo = std::min(b.x_lo, p.x());
      b.x_hi = std::max(b.x_hi, p.x());
      b.y_lo = std::min(b.y_lo, p.y());
      b.y_hi = std::max(b.y_hi, p.y());
    }
  }
  if (!(b.x_lo <= b.x_hi)) b = Bounds{0, 1, 0, 1};
  return b;
}

/// Widens the narrower data range so both axes have the same units per pixel.
void equalise(Bounds& b, double width_px, double height_px) {
  const double per_px = std::max((b.x_hi - b.x_lo) / width_px, (b.y_hi - b.y_lo) / height_px);
  const double cx = 0.5 * (b.x_lo + b.x_hi), cy = 0.5 * (b.y_lo + b.y_hi);
  b.x_lo = cx - 0.5 * per_px * width_px;
  b.x_hi = cx + 0.5 * per_px * width_px;
  b.y_lo = cy - 0.5 * per_px * height_px;
  b.y_hi = cy + 0.5 * per_px * height_px;
}

Bounds padded_bounds(const Panel& panel) {
  Bounds b = data_bounds(panel);
  if (panel.y_from_zero) b.y_lo = std::min(b.y_lo, 0.0);
  if (!(b.x_hi > b.x_lo)) b = {b.x_lo - 0.5, b.x_hi + 0.5, b.y_lo, b.y_hi};
  if (!(b.y_hi > b.y_lo)) b = {b.x_lo, b.x_hi, b.y_lo - 0.5, b.y_hi + 0.5};
  const double pad_x = 0.03 * (b.x_hi - b.x_lo), pad_y = 0.05 * (b.y_hi - b.y_lo);
  return {b.x_lo - pad_x, b.x_hi + pad_x, panel.y_from_zero && b.y_lo >= 0 ? b.y_lo : b.y_lo - pad_y, b.y_hi + pad_y};
}

TextItem horizontal(const Measurer& m, const std::string& text, double size, bool bold, double x, double baseline,
                    double anchor /* 0 left, 0.5 centre, 1 right */) {
  const TextMetrics t = m(text, size, bold);
  TextItem item{text, size, bold, false, {x - anchor * t.width, baseline}, {}};
  item.box = {item.origin.x(), baseline - t.ascent, item.origin.x() + t.width, baseline + t.descent};
  return item;
}

/// Reads bottom to top, centred on `centre_y`, its glyphs' tops at `left`.
TextItem vertical(const Measurer& m, const std::string& text, double size, double left, double centre_y) {
  const TextMetrics t = m(text, size);
  TextItem item{text, size, false, true, {left + t.ascent, centre_y + 0.5 * t.width}, {}};
  item.box = {left, centre_y - 0.5 * t.width, left + t.ascent + t.descent, centre_y + 0.5 * t.width};
  return item;
}

/// The most ticks (at most 7) whose labels, `extent` px each along the axis, are `gap` px apart.
Axis fitted_axis(double lo, double hi, double length_px, double gap, const std::function<double(const Axis&)>& extent) {
  Axis best = nice_axis(lo, hi, 2);
  for (int target = 7; target >= 2; --target) {
    const Axis a = nice_axis(lo, hi, target);
    if (a.ticks.size() < 2) continue;
    const double spacing = (a.ticks[1] - a.ticks[0]) / (hi - lo) * length_px;
    if (spacing >= extent(a) + gap) return a;
    best = a;
  }
  if (best.ticks.size() > 2) best.ticks = {best.ticks.front(), best.ticks.back()};
  return best;
}

double widest_label(const Measurer& m, const Axis& a) {
  double w = 0;
  for (const double t : a.ticks) w = std::max(w, m(tick_label(t, a.decimals), kTickSize).width);
  return w;
}

struct Cell {
  double x0, y0, x1, y1;
};

/// The legend's corner: the one (of those allowed) covering the fewest data points.
Box place_legend(const Panel& panel, const PanelLayout& L, double w, double h) {
  const Box& f = L.frame;
  const double inset = 8;
  std::vector<Box> corners = {{f.x1 - inset - w, f.y0 + inset, f.x1 - inset, f.y0 + inset + h},
                              {f.x0 + inset, f.y0 + inset, f.x0 + inset + w, f.y0 + inset + h},
                              {f.x1 - inset - w, f.y1 - inset - h, f.x1 - inset, f.y1 - inset}};
  if (!panel.scale_bar) corners.push_back({f.x0 + inset, f.y1 - inset - h, f.x0 + inset + w, f.y1 - inset});
  size_t best = 0, best_count = std::numeric_limits<size_t>::max();
  for (size_t c = 0; c < corners.size(); ++c) {
    size_t count = 0;
    for (const Series& s : panel.series) {
      for (const Eigen::Vector2d& p : s.points) {
        const Eigen::Vector2d q = L.to_pixel(p);
        count += q.x() >= corners[c].x0 && q.x() <= corners[c].x1 && q.y() >= corners[c].y0 && q.y() <= corners[c].y1;
      }
    }
    if (count < best_count) {
      best = c;
      best_count = count;
    }
  }
  return corners[best];
}

void layout_legend(const Measurer& m, const Panel& panel, PanelLayout& L, std::vector<TextItem>& texts) {
  std::vector<std::string> names;
  for (const Series& s : panel.series) {
    if (!s.name.empty()) names.push_back(s.name);
  }
  if (!panel.legend || names.empty()) return;
  double w = 0;
  for (const std::string& n : names) w = std::max(w, m(n, kLegendSize).width);
  const double row = m.height(kLegendSize) + 4;
  L.legend = place_legend(panel, L, 8 + kLegendSwatch + 6 + w + 8, static_cast<double>(names.size()) * row + 8);
  const double ascent = m("0", kLegendSize).ascent;
  for (size_t i = 0; i < names.size(); ++i) {
    const double top = L.legend.y0 + 4 + static_cast<double>(i) * row + 2;
    texts.push_back(horizontal(m, names[i], kLegendSize, false, L.legend.x0 + 8 + kLegendSwatch + 6, top + ascent, 0));
  }
}

void layout_scale_bar(const Measurer& m, PanelLayout& L, std::vector<TextItem>& texts) {
  L.scale_bar_m = nice_floor(0.2 * (L.x.hi - L.x.lo));
  L.scale_bar_start = {L.frame.x0 + 16, L.frame.y1 - 14};
  const double px = L.scale_bar_m / (L.x.hi - L.x.lo) * (L.frame.x1 - L.frame.x0);
  texts.push_back(horizontal(m, tick_label(L.scale_bar_m, 0) + " m", kTickSize, false, L.scale_bar_start.x() + 0.5 * px,
                             L.scale_bar_start.y() - 8, 0.5));
}

/// Title and note centred at the top of the cell; returns the y below them.
double layout_titles(const Measurer& m, const Panel& panel, const Cell& cell, std::vector<TextItem>& texts) {
  const double centre = 0.5 * (cell.x0 + cell.x1);
  double top = cell.y0 + kPad;
  texts.push_back(horizontal(m, panel.title, kTitleSize, true, centre, top + m("0", kTitleSize).ascent, 0.5));
  top += m.height(kTitleSize) + 3;
  if (!panel.note.empty()) {
    texts.push_back(horizontal(m, panel.note, kNoteSize, false, centre, top + m("0", kNoteSize).ascent, 0.5));
    top += m.height(kNoteSize) + 3;
  }
  return top;
}

/// The frame's left and right edges and the axes: the margins hold the widest tick labels, which depend
/// on the axes, which (equal aspect) depend on the frame; three passes settle it.
void fit_frame_and_axes(const Measurer& m, const Panel& panel, const Cell& cell, PanelLayout& L) {
  const double h_label = m.height(kLabelSize), h_tick = m.height(kTickSize);
  const Bounds raw = padded_bounds(panel);
  const auto tick_height = [&](const Axis&) { return h_tick; };
  double y_tick_w = 30, c_tick_w = 30;
  for (int pass = 0; pass < 3; ++pass) {
    L.frame.x0 = cell.x0 + kPad + h_label + 6 + y_tick_w + kTickLength + 3;
    L.frame.x1 = cell.x1 - kPad - (panel.color_bar ? 10 + kColorBarWidth + 5 + c_tick_w + 6 + h_label : 8);
    Bounds b = raw;
    if (panel.equal_aspect) equalise(b, L.frame.x1 - L.frame.x0, L.frame.y1 - L.frame.y0);
    L.y = fitted_axis(b.y_lo, b.y_hi, L.frame.y1 - L.frame.y0, 6, tick_height);
    L.x = fitted_axis(b.x_lo, b.x_hi, L.frame.x1 - L.frame.x0, 12, [&](const Axis& a) { return widest_label(m, a); });
    y_tick_w = widest_label(m, L.y);
    if (panel.color_bar) {
      L.color_axis = fitted_axis(panel.color_bar->lo, panel.color_bar->hi, L.frame.y1 - L.frame.y0, 6, tick_height);
      c_tick_w = widest_label(m, L.color_axis);
    }
  }
}

/// The baseline offset that centres a digit vertically on a point.
double digit_centre_shift(const Measurer& m) {
  const TextMetrics t = m("0", kTickSize);
  return 0.5 * t.ascent - 0.5 * t.descent;
}

void layout_axis_texts(const Measurer& m, const Panel& panel, const Cell& cell, const PanelLayout& L,
                       std::vector<TextItem>& texts) {
  const double x_baseline = L.frame.y1 + kTickLength + 3 + m("0", kTickSize).ascent;
  for (const double t : L.x.ticks) {
    texts.push_back(
        horizontal(m, tick_label(t, L.x.decimals), kTickSize, false, L.to_pixel({t, L.y.lo}).x(), x_baseline, 0.5));
  }
  for (const double t : L.y.ticks) {
    texts.push_back(horizontal(m, tick_label(t, L.y.decimals), kTickSize, false, L.frame.x0 - kTickLength - 3,
                               L.to_pixel({L.x.lo, t}).y() + digit_centre_shift(m), 1));
  }
  texts.push_back(horizontal(m, panel.x_label, kLabelSize, false, 0.5 * (L.frame.x0 + L.frame.x1),
                             cell.y1 - kPad - m("0", kLabelSize).descent, 0.5));
  texts.push_back(vertical(m, panel.y_label, kLabelSize, cell.x0 + kPad, 0.5 * (L.frame.y0 + L.frame.y1)));
}

void layout_color_bar(const Measurer& m, const ColorBar& c, PanelLayout& L, std::vector<TextItem>& texts) {
  L.color_bar = {L.frame.x1 + 10, L.frame.y0, L.frame.x1 + 10 + kColorBarWidth, L.frame.y1};
  for (const double t : L.color_axis.ticks) {
    const double v = L.color_bar.y1 - (t - c.lo) / (c.hi - c.lo) * (L.color_bar.y1 - L.color_bar.y0);
    texts.push_back(horizontal(m, tick_label(t, L.color_axis.decimals), kTickSize, false, L.color_bar.x1 + 5,
                               v + digit_centre_shift(m), 0));
  }
  const double label_left = L.color_bar.x1 + 5 + widest_label(m, L.color_axis) + 6;
  texts.push_back(vertical(m, c.label, kLabelSize, label_left, 0.5 * (L.frame.y0 + L.frame.y1)));
}

/// Frame, axes and the texts around them, for one cell of the grid.
PanelLayout layout_panel(const Measurer& m, const Panel& panel, const Cell& cell, std::vector<TextItem>& texts) {
  PanelLayout L;
  L.frame.y0 = layout_titles(m, panel, cell, texts) + 0.5 * m.height(kTickSize) + 2;  // half the top y tick label
  L.frame.y1 = cell.y1 - kPad - m.height(kLabelSize) - 4 - m.height(kTickSize) - kTickLength - 3;
  fit_frame_and_axes(m, panel, cell, L);
  layout_axis_texts(m, panel, cell, L, texts);
  if (panel.color_bar) layout_color_bar(m, *panel.color_bar, L, texts);
  if (panel.scale_bar) layout_scale_bar(m, L, texts);
  layout_legend(m, panel, L, texts);
  return L;
}

}  // namespace

Rgb viridis(double t) {
  // matplotlib's viridis at t = 0, 1/8, ..., 1; linear in between.
  static constexpr std::array<std::array<double, 3>, 9> kStops = {{{68, 1, 84},
                                                                   {71, 44, 122},
                                                                   {59, 81, 139},
                                                                   {44, 113, 142},
                                                                   {33, 144, 141},
                                                                   {39, 173, 129},
                                                                   {92, 200, 99},
                                                                   {170, 220, 50},
                                                                   {253, 231, 37}}};
  if (!std::isfinite(t)) t = 0;
  const double s = std::clamp(t, 0.0, 1.0) * 8;
  const size_t i = std::min<size_t>(static_cast<size_t>(s), 7);
  const double f = s - static_cast<double>(i);
  auto channel = [&](size_t k) {
    return static_cast<uint8_t>(std::lround(kStops[i][k] + f * (kStops[i + 1][k] - kStops[i][k])));
  };
  return {channel(0), channel(1), channel(2)};
}

Eigen::Vector2d PanelLayout::to_pixel(const Eigen::Vector2d& p) const {
  const double u = frame.x0 + (p.x() - x.lo) / (x.hi - x.lo) * (frame.x1 - frame.x0);
  const double v = frame.y1 - (p.y() - y.lo) / (y.hi - y.lo) * (frame.y1 - frame.y0);
  return {u, v};
}

Axis nice_axis(double lo, double hi, int target) {
  if (!(hi > lo)) {
    const double pad = std::max(std::abs(lo) * 0.1, 1e-3);
    lo -= pad;
    hi += pad;
  }
  const double raw = (hi - lo) / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * mag;
  for (const double k : {1.0, 2.0, 5.0}) {
    if (k * mag >= raw) {
      step = k * mag;
      break;
    }
  }
  Axis a;
  a.lo = lo;
  a.hi = hi;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) {
    a.ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  a.decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  return a;
}

std::string tick_label(double value, int decimals) {
  char buf[64];
  if (decimals <= kMaxFixedDecimals && std::abs(value) < 1e7) {
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, value);
  } else {
    std::snprintf(buf, sizeof(buf), "%.3g", value);  // e.g. "2.5e-14"
  }
  return buf;
}

double nice_floor(double x) {
  const double mag = std::pow(10.0, std::floor(std::log10(x)));
  for (const double k : {5.0, 2.0}) {
    if (k * mag <= x) return k * mag;
  }
  return mag;
}

Status validate(const Figure& figure) {
  if (figure.panels.empty()) return make_error(ErrorCode::kInvalidArgument, "figure: no panel to draw");
  if (figure.width < 100 || figure.height < 100 || figure.width > 20000 || figure.height > 20000) {
    return make_error(ErrorCode::kInvalidArgument, "figure: size " + std::to_string(figure.width) + " x " +
                                                       std::to_string(figure.height) + " outside 100..20000");
  }
  for (const Panel& p : figure.panels) {
    for (const Series& s : p.series) {
      if (!s.values.empty() && s.values.size() != s.points.size()) {
        return make_error(ErrorCode::kInvalidArgument, "figure: series '" + s.name + "' in '" + p.title + "' has " +
                                                           std::to_string(s.values.size()) + " values for " +
                                                           std::to_string(s.points.size()) + " points");
      }
      if (s.style == SeriesStyle::kSegments && s.points.size() % 2 != 0) {
        return make_error(ErrorCode::kInvalidArgument,
                          "figure: segment series '" + s.name + "' in '" + p.title + "' has an odd number of points");
      }
    }
  }
  return ok_status();
}

FigureLayout layout_figure(const Figure& figure) {
  FigureLayout out;
  const size_t n = figure.panels.size();
  if (n == 0) return out;
  const size_t columns = figure.columns > 0 ? std::min(static_cast<size_t>(figure.columns), n) : n;
  const size_t rows = (n + columns - 1) / columns;
  const double cw = figure.width / static_cast<double>(columns), ch = figure.height / static_cast<double>(rows);
  const Measurer m;
  for (size_t i = 0; i < n; ++i) {
    const double cx = static_cast<double>(i % columns) * cw, cy = static_cast<double>(i / columns) * ch;
    out.panels.push_back(layout_panel(m, figure.panels[i], {cx, cy, cx + cw, cy + ch}, out.texts));
  }
  std::erase_if(out.texts, [](const TextItem& t) { return t.text.empty(); });
  return out;
}

}  // namespace slict::eval
