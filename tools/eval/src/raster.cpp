// Raster rendering of a Figure: lines (Bresenham with a square brush), tick marks, and text in the
// built-in 5x7 font. Same layout as the SVG (figure.hpp).
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "font5x7.hpp"
#include "slict/eval/plot.hpp"

namespace slict::eval {
namespace {

constexpr Rgb kBlack{0, 0, 0};
constexpr int kTextScale = 2;

struct Clip {
  int x0, y0, x1, y1;  // inclusive
};

class Canvas {
 public:
  Canvas(int width, int height) {
    image_.width = width;
    image_.height = height;
    image_.rgb.assign(3 * static_cast<size_t>(width) * static_cast<size_t>(height), 255);
  }

  void pixel(int x, int y, Rgb c, const Clip& clip) {
    if (x < clip.x0 || x > clip.x1 || y < clip.y0 || y > clip.y1) return;
    if (x < 0 || y < 0 || x >= image_.width || y >= image_.height) return;
    const size_t i = 3 * (static_cast<size_t>(y) * static_cast<size_t>(image_.width) + static_cast<size_t>(x));
    image_.rgb[i] = c.r;
    image_.rgb[i + 1] = c.g;
    image_.rgb[i + 2] = c.b;
  }

  /// Bresenham from (xa, ya) to (xb, yb), each step painting a `brush` x `brush` square.
  void line(int xa, int ya, int xb, int yb, Rgb c, int brush, const Clip& clip) {
    const int dx = std::abs(xb - xa), dy = -std::abs(yb - ya);
    const int sx = xa < xb ? 1 : -1, sy = ya < yb ? 1 : -1;
    int err = dx + dy;
    for (;;) {
      for (int by = 0; by < brush; ++by) {
        for (int bx = 0; bx < brush; ++bx) pixel(xa + bx - brush / 2, ya + by - brush / 2, c, clip);
      }
      if (xa == xb && ya == yb) break;
      const int e2 = 2 * err;
      if (e2 >= dy) {
        err += dy;
        xa += sx;
      }
      if (e2 <= dx) {
        err += dx;
        ya += sy;
      }
    }
  }

  /// Text with its top-left corner at (x, y); vertical text runs bottom to top from (x, y).
  void text(int x, int y, const std::string& s, Rgb c, bool vertical = false) {
    const Clip all{0, 0, image_.width - 1, image_.height - 1};
    const int advance = (font::kWidth + 1) * kTextScale;
    for (size_t k = 0; k < s.size(); ++k) {
      const font::Glyph& g = font::glyph(s[k]);
      const int offset = static_cast<int>(k) * advance;
      for (int row = 0; row < font::kHeight; ++row) {
        for (int col = 0; col < font::kWidth; ++col) {
          if (((g[static_cast<size_t>(row)] >> (font::kWidth - 1 - col)) & 1) == 0) continue;
          for (int sy = 0; sy < kTextScale; ++sy) {
            for (int sx = 0; sx < kTextScale; ++sx) {
              const int gx = offset + col * kTextScale + sx, gy = row * kTextScale + sy;
              if (vertical) {
                pixel(x + gy, y - gx, c, all);
              } else {
                pixel(x + gx, y + gy, c, all);
              }
            }
          }
        }
      }
    }
  }

  Image take() { return std::move(image_); }

 private:
  Image image_;
};

int px(double v) { return static_cast<int>(std::lround(v)); }
int text_width(const std::string& s) { return static_cast<int>(s.size()) * (font::kWidth + 1) * kTextScale; }
constexpr int kTextHeight = font::kHeight * kTextScale;

void draw_axes(Canvas& cv, const Panel& panel, const PanelLayout& L, const Clip& all) {
  const int x0 = px(L.x0), y0 = px(L.y0), x1 = px(L.x1), y1 = px(L.y1);
  cv.line(x0, y0, x1, y0, kBlack, 1, all);
  cv.line(x1, y0, x1, y1, kBlack, 1, all);
  cv.line(x1, y1, x0, y1, kBlack, 1, all);
  cv.line(x0, y1, x0, y0, kBlack, 1, all);
  for (const double t : L.x.ticks) {
    const int u = px(L.to_pixel({t, L.y.lo}).x());
    cv.line(u, y1, u, y1 + 5, kBlack, 1, all);
    const std::string label = tick_label(t, L.x.decimals);
    cv.text(u - text_width(label) / 2, y1 + 9, label, kBlack);
  }
  for (const double t : L.y.ticks) {
    const int v = px(L.to_pixel({L.x.lo, t}).y());
    cv.line(x0 - 5, v, x0, v, kBlack, 1, all);
    const std::string label = tick_label(t, L.y.decimals);
    cv.text(x0 - 8 - text_width(label), v - kTextHeight / 2, label, kBlack);
  }
  cv.text((x0 + x1 - text_width(panel.title)) / 2, y0 - 14 - kTextHeight, panel.title, kBlack);
  cv.text((x0 + x1 - text_width(panel.x_label)) / 2, y1 + 32, panel.x_label, kBlack);
  cv.text(x0 - 76, (y0 + y1 + text_width(panel.y_label)) / 2, panel.y_label, kBlack, true);
}

void draw_series(Canvas& cv, const Series& s, const PanelLayout& L, size_t index) {
  const Clip frame{px(L.x0) + 1, px(L.y0) + 1, px(L.x1) - 1, px(L.y1) - 1};
  for (size_t i = 0; i < s.points.size(); ++i) {
    const Eigen::Vector2d b = L.to_pixel(s.points[i]);
    const Eigen::Vector2d a = i == 0 ? b : L.to_pixel(s.points[i - 1]);
    if (!a.allFinite() || !b.allFinite()) continue;
    cv.line(px(a.x()), px(a.y()), px(b.x()), px(b.y()), s.color, 2, frame);
  }
  const int ly = px(L.y0) + 16 + 18 * static_cast<int>(index);
  cv.line(px(L.x0) + 10, ly, px(L.x0) + 30, ly, s.color, 3, frame);
  cv.text(px(L.x0) + 36, ly - kTextHeight / 2, s.name, kBlack);
}

}  // namespace

Image render_raster(const Figure& figure) {
  Canvas cv(figure.width, figure.height);
  const Clip all{0, 0, figure.width - 1, figure.height - 1};
  const std::vector<PanelLayout> layouts = layout_figure(figure);
  for (size_t i = 0; i < figure.panels.size(); ++i) {
    draw_axes(cv, figure.panels[i], layouts[i], all);
    for (size_t k = 0; k < figure.panels[i].series.size(); ++k) {
      draw_series(cv, figure.panels[i].series[k], layouts[i], k);
    }
  }
  return cv.take();
}

}  // namespace slict::eval
