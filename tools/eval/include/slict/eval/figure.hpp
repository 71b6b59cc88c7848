#pragma once
// A plot as data: panels of polylines with axes. One layout (pixel geometry, ticks) feeds both the SVG
// writer and the raster (PNG) writer, so the two files show the same picture.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace slict::eval {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

struct Series {
  std::string name;
  Rgb color;
  std::vector<Eigen::Vector2d> points;  // data units
};

struct Panel {
  std::string title;
  std::string x_label;
  std::string y_label;
  bool equal_aspect = false;  // same metres per pixel on both axes (top views)
  bool y_from_zero = false;   // the y axis includes 0 (error plots)
  std::vector<Series> series;
};

struct Figure {
  int width = 1200;
  int height = 560;
  std::vector<Panel> panels;  // laid out left to right
};

struct Axis {
  double lo = 0, hi = 1;       // data range shown
  std::vector<double> ticks;   // inside [lo, hi]
  int decimals = 0;            // for tick labels
};

/// Pixel geometry of one panel: the plot frame (x0, y0 top-left, x1, y1 bottom-right) and its axes.
struct PanelLayout {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  Axis x, y;
  Eigen::Vector2d to_pixel(const Eigen::Vector2d& p) const;
};

std::vector<PanelLayout> layout_figure(const Figure& figure);
/// Ticks at 1, 2 or 5 times a power of ten, about `target` of them, covering [lo, hi].
Axis nice_axis(double lo, double hi, int target);
/// Fixed with `decimals` places; "%.3g" when that would need more than 4 decimals or 8 digits.
std::string tick_label(double value, int decimals);

}  // namespace slict::eval
