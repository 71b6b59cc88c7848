// Drawing a laid-out Figure with cairo: one routine for the PNG, SVG and PDF surfaces.
#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <memory>

#include "cairo_text.hpp"
#include "slict/eval/figure.hpp"

namespace slict::eval {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kColorLevels = 64;  // a value-coloured line is drawn in runs of one of these colours

void set_color(cairo_t* cr, Rgb c, double alpha = 1.0) {
  cairo_set_source_rgba(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0, alpha);
}

int level_of(const ColorBar& bar, double value) {
  const double t = (value - bar.lo) / (bar.hi - bar.lo);
  return std::clamp(static_cast<int>(std::floor((std::isfinite(t) ? t : 0.0) * kColorLevels)), 0, kColorLevels - 1);
}

Rgb level_color(int level) { return viridis((level + 0.5) / kColorLevels); }

void stroke_style(cairo_t* cr, const Series& s) {
  cairo_set_line_width(cr, s.width);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  const double dashes[] = {6, 4};
  cairo_set_dash(cr, dashes, s.dashed ? 2 : 0, 0);
}

/// A polyline; with values, in runs of equal colour level (each run one path).
void draw_line(cairo_t* cr, const Series& s, const PanelLayout& L, const std::optional<ColorBar>& bar) {
  stroke_style(cr, s);
  const bool by_value = !s.values.empty() && bar;
  int run_level = -1;
  bool open = false;
  for (size_t i = 0; i < s.points.size(); ++i) {
    if (!s.points[i].allFinite()) {
      if (open) cairo_stroke(cr);
      open = false;
      continue;
    }
    const Eigen::Vector2d q = L.to_pixel(s.points[i]);
    const int level =
        by_value && i + 1 < s.points.size() ? level_of(*bar, 0.5 * (s.values[i] + s.values[i + 1])) : run_level;
    if (!open) {
      cairo_move_to(cr, q.x(), q.y());
      open = true;
      run_level = level;
      continue;
    }
    cairo_line_to(cr, q.x(), q.y());
    if (by_value && level != run_level) {
      set_color(cr, level_color(run_level));
      cairo_stroke(cr);
      cairo_move_to(cr, q.x(), q.y());
      run_level = level;
    }
  }
  if (!open) return;
  set_color(cr, by_value ? level_color(run_level) : s.color);
  cairo_stroke(cr);
}

Rgb point_color(const Series& s, size_t i, const std::optional<ColorBar>& bar) {
  if (s.values.empty() || !bar) return s.color;
  return level_color(level_of(*bar, s.values[i]));
}

void draw_marks(cairo_t* cr, const Series& s, const PanelLayout& L, const std::optional<ColorBar>& bar) {
  // Squares of a data-unit cell overlap by half a pixel, so that anti-aliasing leaves no seams between them.
  const double side = s.cell > 0 ? s.cell / (L.x.hi - L.x.lo) * (L.frame.x1 - L.frame.x0) + 0.5 : s.width;
  for (size_t i = 0; i < s.points.size(); ++i) {
    if (!s.points[i].allFinite()) continue;
    const Eigen::Vector2d q = L.to_pixel(s.points[i]);
    set_color(cr, point_color(s, i, bar));
    if (s.style == SeriesStyle::kDots) {
      cairo_rectangle(cr, q.x() - 0.5 * side, q.y() - 0.5 * side, side, side);
    } else {
      cairo_arc(cr, q.x(), q.y(), s.width + 1.5, 0, 2 * kPi);
    }
    cairo_fill(cr);
  }
}

void draw_segments(cairo_t* cr, const Series& s, const PanelLayout& L) {
  stroke_style(cr, s);
  set_color(cr, s.color);
  for (size_t i = 0; i + 1 < s.points.size(); i += 2) {
    if (!s.points[i].allFinite() || !s.points[i + 1].allFinite()) continue;
    const Eigen::Vector2d a = L.to_pixel(s.points[i]), b = L.to_pixel(s.points[i + 1]);
    cairo_move_to(cr, a.x(), a.y());
    cairo_line_to(cr, b.x(), b.y());
  }
  cairo_stroke(cr);
}

void draw_series(cairo_t* cr, const Panel& panel, const PanelLayout& L) {
  cairo_save(cr);
  cairo_rectangle(cr, L.frame.x0, L.frame.y0, L.frame.x1 - L.frame.x0, L.frame.y1 - L.frame.y0);
  cairo_clip(cr);
  for (const Series& s : panel.series) {
    switch (s.style) {
      case SeriesStyle::kLine:
        draw_line(cr, s, L, panel.color_bar);
        break;
      case SeriesStyle::kLineMarkers:
        draw_line(cr, s, L, panel.color_bar);
        draw_marks(cr, s, L, panel.color_bar);
        break;
      case SeriesStyle::kDots:
        draw_marks(cr, s, L, panel.color_bar);
        break;
      case SeriesStyle::kSegments:
        draw_segments(cr, s, L);
        break;
    }
  }
  cairo_restore(cr);
}

void draw_axes(cairo_t* cr, const PanelLayout& L) {
  const Box& f = L.frame;
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_set_line_width(cr, 1);
  set_color(cr, Rgb{225, 225, 225});  // grid
  for (const double t : L.x.ticks) {
    const double u = L.to_pixel({t, L.y.lo}).x();
    cairo_move_to(cr, u, f.y0);
    cairo_line_to(cr, u, f.y1);
  }
  for (const double t : L.y.ticks) {
    const double v = L.to_pixel({L.x.lo, t}).y();
    cairo_move_to(cr, f.x0, v);
    cairo_line_to(cr, f.x1, v);
  }
  cairo_stroke(cr);
  set_color(cr, Rgb{0, 0, 0});
  for (const double t : L.x.ticks) {
    const double u = L.to_pixel({t, L.y.lo}).x();
    cairo_move_to(cr, u, f.y1);
    cairo_line_to(cr, u, f.y1 + 5);
  }
  for (const double t : L.y.ticks) {
    const double v = L.to_pixel({L.x.lo, t}).y();
    cairo_move_to(cr, f.x0 - 5, v);
    cairo_line_to(cr, f.x0, v);
  }
  cairo_stroke(cr);
}

void draw_frame(cairo_t* cr, const PanelLayout& L) {
  set_color(cr, Rgb{0, 0, 0});
  cairo_set_line_width(cr, 1);
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_rectangle(cr, L.frame.x0, L.frame.y0, L.frame.x1 - L.frame.x0, L.frame.y1 - L.frame.y0);
  cairo_stroke(cr);
}

void draw_color_bar(cairo_t* cr, const Panel& panel, const PanelLayout& L) {
  if (!panel.color_bar) return;
  const Box& b = L.color_bar;
  const ColorBar& c = *panel.color_bar;
  const double h = (b.y1 - b.y0) / kColorLevels;
  for (int k = 0; k < kColorLevels; ++k) {  // the same levels the series are drawn in
    set_color(cr, level_color(k));
    cairo_rectangle(cr, b.x0, b.y1 - (k + 1) * h, b.x1 - b.x0, h + 0.5);
    cairo_fill(cr);
  }
  set_color(cr, Rgb{0, 0, 0});
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, b.x0, b.y0, b.x1 - b.x0, b.y1 - b.y0);
  for (const double t : L.color_axis.ticks) {
    const double v = b.y1 - (t - c.lo) / (c.hi - c.lo) * (b.y1 - b.y0);
    cairo_move_to(cr, b.x1, v);
    cairo_line_to(cr, b.x1 + 3, v);
  }
  cairo_stroke(cr);
}

void draw_legend(cairo_t* cr, const Panel& panel, const PanelLayout& L, const std::vector<const TextItem*>& names) {
  if (L.legend.empty()) return;
  const Box& b = L.legend;
  cairo_rectangle(cr, b.x0, b.y0, b.x1 - b.x0, b.y1 - b.y0);
  set_color(cr, Rgb{255, 255, 255}, 0.85);
  cairo_fill_preserve(cr);
  set_color(cr, Rgb{150, 150, 150});
  cairo_set_line_width(cr, 1);
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_stroke(cr);
  size_t k = 0;
  for (const Series& s : panel.series) {
    if (s.name.empty() || k >= names.size()) continue;
    const TextItem& t = *names[k++];
    const double y = 0.5 * (t.box.y0 + t.box.y1);
    const bool by_value = !s.values.empty() && panel.color_bar;
    Series swatch = s;
    swatch.width = s.style == SeriesStyle::kDots ? std::max(s.width, 3.0) : s.width;
    stroke_style(cr, swatch);
    set_color(cr, by_value ? viridis(0.5) : s.color);
    if (s.style == SeriesStyle::kDots) {
      cairo_rectangle(cr, b.x0 + 8 + 12 - 3, y - 3, 6, 6);
      cairo_fill(cr);
    } else {
      cairo_move_to(cr, b.x0 + 8, y);
      cairo_line_to(cr, b.x0 + 8 + 24, y);
      cairo_stroke(cr);
    }
  }
}

void draw_scale_bar(cairo_t* cr, const PanelLayout& L) {
  if (!(L.scale_bar_m > 0)) return;
  const double px = L.scale_bar_m / (L.x.hi - L.x.lo) * (L.frame.x1 - L.frame.x0);
  const Eigen::Vector2d a = L.scale_bar_start;
  set_color(cr, Rgb{0, 0, 0});
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_set_line_width(cr, 2);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  cairo_move_to(cr, a.x(), a.y() - 4);
  cairo_line_to(cr, a.x(), a.y());
  cairo_line_to(cr, a.x() + px, a.y());
  cairo_line_to(cr, a.x() + px, a.y() - 4);
  cairo_stroke(cr);
}

void draw_text(cairo_t* cr, const TextItem& t) {
  detail::select_font(cr, t.size, t.bold);
  set_color(cr, Rgb{0, 0, 0});
  cairo_save(cr);
  cairo_move_to(cr, t.origin.x(), t.origin.y());
  if (t.vertical) cairo_rotate(cr, -kPi / 2);
  cairo_show_text(cr, t.text.c_str());
  cairo_restore(cr);
}

/// The legend's texts of each panel, in series order (layout_figure adds them last for each panel).
std::vector<std::vector<const TextItem*>> legend_texts(const Figure& figure, const FigureLayout& layout) {
  std::vector<std::vector<const TextItem*>> out(figure.panels.size());
  for (size_t i = 0; i < figure.panels.size(); ++i) {
    const Box& b = layout.panels[i].legend;
    if (b.empty()) continue;
    for (const TextItem& t : layout.texts) {
      if (b.contains(t.box)) out[i].push_back(&t);
    }
  }
  return out;
}

void draw(cairo_t* cr, const Figure& figure) {
  const FigureLayout layout = layout_figure(figure);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  const auto legends = legend_texts(figure, layout);
  for (size_t i = 0; i < figure.panels.size(); ++i) {
    const PanelLayout& L = layout.panels[i];
    draw_axes(cr, L);
    draw_series(cr, figure.panels[i], L);
    draw_frame(cr, L);
    draw_color_bar(cr, figure.panels[i], L);
    draw_scale_bar(cr, L);
    draw_legend(cr, figure.panels[i], L, legends[i]);
  }
  for (const TextItem& t : layout.texts) draw_text(cr, t);
}

std::string lower_extension(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

Status cairo_failure(const std::string& path, cairo_status_t status) {
  return make_error(ErrorCode::kIo, path + ": cannot write the plot (" + cairo_status_to_string(status) + ")");
}

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;

/// Draws on `surface` and finishes it (for SVG and PDF, finishing writes the file).
Status draw_on(const std::string& path, cairo_surface_t* surface, const Figure& figure) {
  if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) return cairo_failure(path, cairo_surface_status(surface));
  cairo_t* cr = cairo_create(surface);
  draw(cr, figure);
  const cairo_status_t drawn = cairo_status(cr);
  cairo_destroy(cr);
  if (drawn != CAIRO_STATUS_SUCCESS) return cairo_failure(path, drawn);
  cairo_surface_finish(surface);
  if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) return cairo_failure(path, cairo_surface_status(surface));
  return ok_status();
}

}  // namespace

Status write_plot(const std::string& path, const Figure& figure) {
  const std::string ext = lower_extension(path);
  if (ext != "png" && ext != "svg" && ext != "pdf") {
    return make_error(ErrorCode::kInvalidArgument, path + ": plot file must end in .png, .svg or .pdf");
  }
  if (Status valid = validate(figure); !valid.ok()) return valid.error().wrap(path);
  const double w = figure.width, h = figure.height;
  if (ext == "svg")
    return draw_on(path, SurfacePtr(cairo_svg_surface_create(path.c_str(), w, h), cairo_surface_destroy).get(), figure);
  if (ext == "pdf")
    return draw_on(path, SurfacePtr(cairo_pdf_surface_create(path.c_str(), w, h), cairo_surface_destroy).get(), figure);
  SurfacePtr image(cairo_image_surface_create(CAIRO_FORMAT_RGB24, figure.width, figure.height), cairo_surface_destroy);
  cairo_t* cr = cairo_create(image.get());
  draw(cr, figure);
  cairo_destroy(cr);
  const cairo_status_t written = cairo_surface_write_to_png(image.get(), path.c_str());
  if (written != CAIRO_STATUS_SUCCESS) return cairo_failure(path, written);
  return ok_status();
}

}  // namespace slict::eval
