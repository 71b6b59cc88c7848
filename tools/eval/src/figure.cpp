#include "slict/eval/figure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace slict::eval {
namespace {

constexpr int kMaxFixedDecimals = 4;
constexpr double kMarginLeft = 80, kMarginRight = 20, kMarginTop = 50, kMarginBottom = 60, kGap = 40;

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

}  // namespace

Eigen::Vector2d PanelLayout::to_pixel(const Eigen::Vector2d& p) const {
  const double u = x0 + (p.x() - x.lo) / (x.hi - x.lo) * (x1 - x0);
  const double v = y1 - (p.y() - y.lo) / (y.hi - y.lo) * (y1 - y0);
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
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * mag >= raw) {
      step = m * mag;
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
    std::snprintf(buf, sizeof(buf), "%.3g", value);  // e.g. "2.5e-14": short, and the font has 'e'
  }
  return buf;
}

std::vector<PanelLayout> layout_figure(const Figure& figure) {
  std::vector<PanelLayout> out;
  const size_t n = figure.panels.size();
  if (n == 0) return out;
  const double slot = (figure.width - kGap * static_cast<double>(n - 1)) / static_cast<double>(n);
  for (size_t i = 0; i < n; ++i) {
    PanelLayout L;
    L.x0 = static_cast<double>(i) * (slot + kGap) + kMarginLeft;
    L.x1 = static_cast<double>(i) * (slot + kGap) + slot - kMarginRight;
    L.y0 = kMarginTop;
    L.y1 = figure.height - kMarginBottom;
    Bounds b = data_bounds(figure.panels[i]);
    if (figure.panels[i].y_from_zero) b.y_lo = std::min(b.y_lo, 0.0);
    const double pad_x = 0.03 * (b.x_hi - b.x_lo), pad_y = 0.05 * (b.y_hi - b.y_lo);
    b = {b.x_lo - pad_x, b.x_hi + pad_x, b.y_lo - pad_y, b.y_hi + pad_y};
    if (figure.panels[i].equal_aspect) equalise(b, L.x1 - L.x0, L.y1 - L.y0);
    L.x = nice_axis(b.x_lo, b.x_hi, 6);
    L.y = nice_axis(b.y_lo, b.y_hi, 6);
    out.push_back(L);
  }
  return out;
}

}  // namespace slict::eval
