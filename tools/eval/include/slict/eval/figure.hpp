#pragma once
// A figure as data: a grid of panels, each with series, axes and optionally a legend, a colour bar and
// a scale bar. layout_figure() places every frame and every text, measuring the text in the font cairo
// draws it with, so that no two texts overlap; write_plot() draws that layout with cairo as PNG, SVG or
// PDF (one code path, chosen by the file's extension).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/status.hpp"

namespace slict::eval {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

/// Viridis (matplotlib's default colour map, perceptually uniform): t in [0, 1], clamped.
Rgb viridis(double t);

enum class SeriesStyle {
  kLine,         // a polyline; a non-finite point breaks it
  kLineMarkers,  // a polyline with a disc at every point
  kDots,         // a square at every point: `cell` data units wide, or `width` px when cell is 0
  kSegments,     // points [2k, 2k+1] joined, one segment each
};

struct Series {
  std::string name;  // legend entry; "" = not in the legend
  Rgb color;
  SeriesStyle style = SeriesStyle::kLine;
  double width = 1.5;  // line width in px; the square's side for kDots
  bool dashed = false;
  double cell = 0;                      // kDots: the square's side in data units (x axis), 0 = `width` px
  std::vector<Eigen::Vector2d> points;  // data units
  /// Empty, or one per point: the point is coloured by the panel's colour bar instead of `color`.
  std::vector<double> values;
};

struct ColorBar {
  std::string label;
  double lo = 0, hi = 1;  // values mapped to the ends of the colour map (values outside are clamped)
};

struct Panel {
  std::string title;
  std::string note;  // a second, smaller line under the title ("" = none)
  std::string x_label;
  std::string y_label;
  bool equal_aspect = false;  // same data units per pixel on both axes (top views)
  bool y_from_zero = false;   // the y axis includes 0 (error plots)
  bool legend = false;        // a box naming the series with a name
  bool scale_bar = false;     // a bar of a round length (data units, metres) in the lower left corner
  std::optional<ColorBar> color_bar;
  std::vector<Series> series;
};

struct Figure {
  int width = 1200;  // px (PNG) or pt (SVG, PDF)
  int height = 560;
  int columns = 0;  // panels per row, filled left to right then top to bottom; 0 = all in one row
  std::vector<Panel> panels;
};

struct Axis {
  double lo = 0, hi = 1;      // data range shown
  std::vector<double> ticks;  // inside [lo, hi]
  int decimals = 0;           // for tick labels
};

/// A rectangle in figure coordinates (x to the right, y down).
struct Box {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return !(x1 > x0 && y1 > y0); }
  bool overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  bool contains(const Box& o) const { return o.x0 >= x0 && o.x1 <= x1 && o.y0 >= y0 && o.y1 <= y1; }
};

/// A text as it will be drawn: `origin` is the start of the baseline (for vertical text, read bottom to
/// top, the baseline runs upwards from it); `box` is what it covers.
struct TextItem {
  std::string text;
  double size = 12;  // font size
  bool bold = false;
  bool vertical = false;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  Box box;
};

/// Pixel geometry of one panel.
struct PanelLayout {
  Box frame;  // the plot area
  Axis x, y;
  Box color_bar;  // empty without a colour bar
  Axis color_axis;
  Box legend;                                                 // empty without a legend
  double scale_bar_m = 0;                                     // length of the scale bar in data units (0: none)
  Eigen::Vector2d scale_bar_start = Eigen::Vector2d::Zero();  // left end, px
  Eigen::Vector2d to_pixel(const Eigen::Vector2d& p) const;
};

struct FigureLayout {
  std::vector<PanelLayout> panels;
  std::vector<TextItem> texts;  // every text of the figure
};

/// Errors: a figure with no panel, a size below 100 x 100 or above 20000 x 20000, or a series whose
/// `values` are neither empty nor one per point, or a kSegments series with an odd number of points.
Status validate(const Figure& figure);
/// The layout of a valid figure.
FigureLayout layout_figure(const Figure& figure);
/// Ticks at 1, 2 or 5 times a power of ten, about `target` of them, covering [lo, hi].
Axis nice_axis(double lo, double hi, int target);
/// Fixed with `decimals` places; "%.3g" when that would need more than 4 decimals or 8 digits.
std::string tick_label(double value, int decimals);
/// The largest 1, 2 or 5 times a power of ten not above `x` (> 0).
double nice_floor(double x);

/// Writes `figure` to `path` as PNG, SVG or PDF by the extension (case-insensitive); any other extension,
/// an invalid figure or a file that cannot be written is an error naming the path.
Status write_plot(const std::string& path, const Figure& figure);

}  // namespace slict::eval
