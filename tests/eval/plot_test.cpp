// The figures, checked on what is drawn: PNGs decoded with cairo (an independent PNG reader, libpng
// underneath) at the stated size, series at the pixels the axis mapping predicts, no two texts overlapping,
// the map's height colours where the map is; SVG and PDF files well formed. (check_plot_files.py reads the
// slict_eval executable's files with other programs: Python's parsers, pdftotext and rsvg-convert.)
#include <cairo.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include <gtest/gtest.h>

#include "slict/eval/plot.hpp"
#include "test_util.hpp"

namespace slict::eval {
namespace {

/// A decoded PNG (cairo's ARGB32 or RGB24: native-endian 32-bit pixels, 0x00RRGGBB in the low bytes).
class Png {
 public:
  explicit Png(const std::string& path)
      : surface_(cairo_image_surface_create_from_png(path.c_str()), cairo_surface_destroy) {}
  bool ok() const { return cairo_surface_status(surface_.get()) == CAIRO_STATUS_SUCCESS; }
  int width() const { return cairo_image_surface_get_width(surface_.get()); }
  int height() const { return cairo_image_surface_get_height(surface_.get()); }
  Rgb at(int x, int y) const {
    const unsigned char* row = cairo_image_surface_get_data(surface_.get()) +
                               static_cast<ptrdiff_t>(y) * cairo_image_surface_get_stride(surface_.get());
    uint32_t v = 0;
    std::memcpy(&v, row + 4 * x, 4);
    return {static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 8), static_cast<uint8_t>(v)};
  }
  Rgb at(const Eigen::Vector2d& p) const {
    return at(static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y())));
  }
  size_t count_near(Rgb c, double tolerance) const;

 private:
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface_;
};

double distance(Rgb a, Rgb b) {
  const double dr = a.r - b.r, dg = a.g - b.g, db = a.b - b.b;
  return std::sqrt(dr * dr + dg * dg + db * db);
}

size_t Png::count_near(Rgb c, double tolerance) const {
  size_t n = 0;
  for (int y = 0; y < height(); ++y) {
    for (int x = 0; x < width(); ++x) n += distance(at(x, y), c) <= tolerance;
  }
  return n;
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

Evaluation sample_evaluation(double offset_x = 0.01) {
  const auto ref = test::curve(300);
  std::vector<StampedPose> est = ref;
  for (size_t i = 0; i < est.size(); ++i)
    est[i].pose.p += Eigen::Vector3d(offset_x * static_cast<double>(i % 40), 0, 0);
  return *evaluate(est, ref, EvalOptions{});
}

constexpr Rgb kGreen{0, 170, 0};
constexpr Rgb kWhite{255, 255, 255};

/// One panel: a circle of radius 5 around (2, 3) drawn 3 px wide in green, equal aspect.
Figure circle_figure() {
  Figure f;
  f.width = 700;
  f.height = 500;
  Panel p;
  p.title = "circle";
  p.x_label = "x (m)";
  p.y_label = "y (m)";
  p.equal_aspect = true;
  Series s{"circle", kGreen, SeriesStyle::kLine, 3.0, false, 0, {}, {}};
  for (int i = 0; i <= 360; ++i) {
    const double a = i * 3.14159265358979323846 / 180;
    s.points.emplace_back(2 + 5 * std::cos(a), 3 + 5 * std::sin(a));
  }
  p.series.push_back(s);
  f.panels.push_back(p);
  return f;
}

TEST(Plot, ASeriesLandsWhereTheAxisMappingPutsIt) {
  const Figure fig = circle_figure();
  const std::string path = test::tmp_path("circle.png");
  ASSERT_TRUE(write_plot(path, fig).ok());
  const Png png(path);
  ASSERT_TRUE(png.ok());
  ASSERT_EQ(png.width(), 700);
  ASSERT_EQ(png.height(), 500);
  const PanelLayout L = layout_figure(fig).panels.at(0);
  // Equal aspect: the same metres per pixel on both axes.
  EXPECT_NEAR((L.x.hi - L.x.lo) / (L.frame.x1 - L.frame.x0), (L.y.hi - L.y.lo) / (L.frame.y1 - L.frame.y0), 1e-12);
  const Eigen::Vector2d centre = L.to_pixel({2, 3});
  for (int deg = 0; deg < 360; deg += 15) {
    const double a = deg * 3.14159265358979323846 / 180;
    const Eigen::Vector2d on = L.to_pixel({2 + 5 * std::cos(a), 3 + 5 * std::sin(a)});
    // The pixel under the predicted point is green (a 3 px line covers it, anti-aliasing blends the edges only).
    EXPECT_LT(distance(png.at(on), kGreen), 60) << deg << " deg at " << on.transpose();
    // 12 px inside the circle there is no green.
    const Eigen::Vector2d inside = on + 12 * (centre - on).normalized();
    EXPECT_GT(distance(png.at(inside), kGreen), 120) << deg << " deg";
  }
  EXPECT_GT(distance(png.at(centre), kGreen), 120);
  // The y axis points up: the top of the circle is above its centre on the picture.
  EXPECT_LT(L.to_pixel({2, 8}).y(), centre.y());
}

/// Every text inside the figure, no two overlapping, and none over a plot frame except the legend's
/// (inside its box) and the scale bar's.
void expect_clean_layout(const Figure& fig) {
  const FigureLayout layout = layout_figure(fig);
  ASSERT_EQ(layout.panels.size(), fig.panels.size());
  const Box page{0, 0, static_cast<double>(fig.width), static_cast<double>(fig.height)};
  for (size_t i = 0; i < layout.texts.size(); ++i) {
    const TextItem& t = layout.texts[i];
    EXPECT_TRUE(page.contains(t.box)) << "'" << t.text << "' leaves the figure";
    for (size_t j = i + 1; j < layout.texts.size(); ++j) {
      EXPECT_FALSE(t.box.overlaps(layout.texts[j].box))
          << "'" << t.text << "' overlaps '" << layout.texts[j].text << "'";
    }
    for (size_t k = 0; k < layout.panels.size(); ++k) {
      const PanelLayout& L = layout.panels[k];
      const bool legend = !L.legend.empty() && L.legend.contains(t.box);
      const bool scale = L.scale_bar_m > 0 && t.text == tick_label(L.scale_bar_m, 0) + " m";
      if (!legend && !scale) {
        EXPECT_FALSE(L.frame.overlaps(t.box)) << "'" << t.text << "' over the frame of panel " << k;
      }
    }
  }
}

TEST(Plot, NoTextOverlapsAnother) {
  expect_clean_layout(make_figure(sample_evaluation()));
  const Evaluation a = sample_evaluation(0.01), b = sample_evaluation(0.03), c = sample_evaluation(0.002);
  expect_clean_layout(make_figure({{"a_rather_long_estimate_name.tum", &a}, {"b.tum", &b}, {"c.tum", &c}}));
  // Long tick labels: values near 1e5 that need decimals (the old y label ran into such ticks).
  Figure wide;
  wide.width = 500;
  wide.height = 300;
  Panel p;
  p.title = "large values";
  p.x_label = "time (s)";
  p.y_label = "a long y axis label (m)";
  Series s{"s", kGreen, SeriesStyle::kLine, 1.5, false, 0, {}, {}};
  for (int i = 0; i < 50; ++i) s.points.emplace_back(123456.0 + i * 0.013, 100000.0 + 0.01 * i);
  p.series.push_back(s);
  p.color_bar = ColorBar{"colour (units)", -123456.7, 98765.4};
  wide.panels.push_back(p);
  expect_clean_layout(wide);
  const FigureLayout L = layout_figure(wide);
  EXPECT_GE(L.panels[0].x.ticks.size(), 2u);
  EXPECT_GE(L.panels[0].y.ticks.size(), 2u);
}

TEST(Plot, EvaluationFigureHasThePanelsOfEvo) {
  const Evaluation a = sample_evaluation(0.01), b = sample_evaluation(0.03);
  const Figure one = make_figure(a, "est.tum");
  ASSERT_EQ(one.panels.size(), 6u);  // top view, ATE over time, RPE per segment, x, y, z
  EXPECT_EQ(one.columns, 3);
  ASSERT_TRUE(one.panels[0].color_bar.has_value());
  EXPECT_DOUBLE_EQ(one.panels[0].color_bar->hi, a.ate.translation_m.max);
  // The top view's estimate is coloured by the ATE of each pair.
  EXPECT_EQ(one.panels[0].series[1].values, a.ate.translation_errors_m);
  const Figure two = make_figure({{"a.tum", &a}, {"b.tum", &b}});
  ASSERT_EQ(two.panels.size(), 7u);  // a top view per estimate
  EXPECT_EQ(two.panels[0].title, "Top view: a.tum");
  EXPECT_EQ(two.panels[1].title, "Top view: b.tum");
  // One colour scale for both top views: the larger error.
  EXPECT_DOUBLE_EQ(two.panels[0].color_bar->hi, b.ate.translation_m.max);
  EXPECT_DOUBLE_EQ(two.panels[1].color_bar->hi, b.ate.translation_m.max);
  for (size_t k = 2; k < two.panels.size(); ++k) {
    ASSERT_EQ(two.panels[k].series.size(), 2u) << two.panels[k].title;
    EXPECT_TRUE(two.panels[k].legend);
    EXPECT_EQ(two.panels[k].series[0].name, "a.tum");
    EXPECT_EQ(two.panels[k].series[1].name, "b.tum");
    EXPECT_EQ(two.panels[k].series[1].color, estimate_color(1));
  }
  // Per-axis panels: reference - estimate along the axis, at each pair's time.
  const Series& x = two.panels[4].series[0];
  ASSERT_EQ(x.points.size(), a.ref.size());
  EXPECT_NEAR(x.points[7].y(), a.ref[7].p.x() - a.est_aligned[7].p.x(), 1e-12);
  EXPECT_NEAR(x.points[7].x(), (a.stamps[7] - a.stamps[0]).seconds(), 1e-9);
  // RPE per segment length: one marker per length with segments.
  const Series& rpe = two.panels[3].series[0];
  ASSERT_FALSE(rpe.points.empty());
  EXPECT_EQ(rpe.points.front().x(), a.rpe_segments.per_length.front().length_m);
  EXPECT_EQ(rpe.points.front().y(), a.rpe_segments.per_length.front().translation_pct);
}

TEST(Plot, SegmentLengthsAreKittisOrScaledToTheTrajectory) {
  const SegmentLengthChoice kitti = choose_segment_lengths({}, 1200);
  EXPECT_EQ(kitti.source, SegmentLengths::kKitti);
  EXPECT_EQ(kitti.lengths_m, (std::vector<double>{100, 200, 300, 400, 500, 600, 700, 800}));
  const SegmentLengthChoice scaled = choose_segment_lengths({}, 312);  // 31.2 -> 20 m steps
  EXPECT_EQ(scaled.source, SegmentLengths::kScaled);
  EXPECT_EQ(scaled.lengths_m, (std::vector<double>{20, 40, 60, 80, 100, 120, 140, 160}));
  const SegmentLengthChoice given = choose_segment_lengths({3, 7}, 312);
  EXPECT_EQ(given.source, SegmentLengths::kGiven);
  EXPECT_EQ(given.lengths_m, (std::vector<double>{3, 7}));
  // sample_evaluation's path is about 40 m: lengths scaled, and the figure says so.
  const Evaluation ev = sample_evaluation();
  EXPECT_EQ(ev.segment_lengths, SegmentLengths::kScaled);
  double path = 0;
  for (size_t i = 1; i < ev.ref.size(); ++i) path += (ev.ref[i].p - ev.ref[i - 1].p).norm();
  EXPECT_NEAR(ev.path_length_m, path, 1e-9);
  ASSERT_LT(path, 800);
  ASSERT_EQ(ev.rpe_segments.per_length.size(), 8u);
  EXPECT_EQ(ev.rpe_segments.per_length[0].length_m, nice_floor(path / 10));
  const std::string note = segment_lengths_note(ev);
  EXPECT_NE(note.find("scaled to the"), std::string::npos) << note;
  EXPECT_NE(note.find("KITTI: 100-800 m"), std::string::npos) << note;
  EXPECT_EQ(make_figure(ev).panels[2].note, note);
}

TEST(Plot, PngSvgAndPdfFromOneFigure) {
  const Figure fig = make_figure(sample_evaluation(), "est.tum");
  for (const char* name : {"eval.png", "eval.SVG", "eval.pdf"})
    ASSERT_TRUE(write_plot(test::tmp_path(name), fig).ok()) << name;
  const Png png(test::tmp_path("eval.png"));
  ASSERT_TRUE(png.ok());
  EXPECT_EQ(png.width(), fig.width);
  EXPECT_EQ(png.height(), fig.height);
  EXPECT_GT(png.count_near(estimate_color(0), 40), 300u);  // the lines of the time and segment panels
  EXPECT_GT(png.count_near(Rgb{0, 0, 0}, 40), 2000u);      // frames, ticks and text
  const std::string svg = read_file(test::tmp_path("eval.SVG"));
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("width=\"" + std::to_string(fig.width) + "pt\""), std::string::npos) << svg.substr(0, 300);
  EXPECT_NE(svg.rfind("</svg>"), std::string::npos);
  const std::string pdf = read_file(test::tmp_path("eval.pdf"));
  EXPECT_EQ(pdf.rfind("%PDF-", 0), 0u);
  EXPECT_NE(pdf.find("%%EOF", pdf.size() - 8), std::string::npos);
  EXPECT_NE(pdf.find("/MediaBox [ 0 0 " + std::to_string(fig.width) + " " + std::to_string(fig.height) + " ]"),
            std::string::npos);
}

TEST(Plot, BadFiguresAndPathsAreErrorsNamingThem) {
  const Figure fig = circle_figure();
  const Status bmp = write_plot(test::tmp_path("plot.bmp"), fig);
  ASSERT_FALSE(bmp.ok());
  EXPECT_NE(bmp.error().message.find("plot.bmp"), std::string::npos);
  EXPECT_NE(bmp.error().message.find(".png, .svg or .pdf"), std::string::npos);
  for (const char* ext : {"png", "svg", "pdf"}) {
    const std::string path = std::string("/nonexistent_dir/plot.") + ext;
    const Status s = write_plot(path, fig);
    ASSERT_FALSE(s.ok()) << ext;
    EXPECT_NE(s.error().to_string().find(path), std::string::npos) << s.error().to_string();
  }
  EXPECT_FALSE(write_plot(test::tmp_path("empty.png"), Figure{}).ok());
  Figure mismatch = fig;
  mismatch.panels[0].series[0].values = {1.0, 2.0};
  const Status m = write_plot(test::tmp_path("mismatch.png"), mismatch);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().to_string().find("2 values for 361 points"), std::string::npos) << m.error().to_string();
  Figure tiny = fig;
  tiny.width = 10;
  EXPECT_FALSE(write_plot(test::tmp_path("tiny.png"), tiny).ok());
}

TEST(Plot, MapPictureShowsHeightColoursWhereTheMapIs) {
  // Ground (z = 0) on x in [0, 20], a roof (z = 4) on x in [30, 40], nothing between; y in [0, 20].
  MapPicture m;
  for (double x = 0; x <= 40; x += 0.05) {
    if (x > 20 && x < 30) continue;
    for (double y = 0; y <= 20; y += 0.05) m.points.emplace_back(x, y, x < 25 ? 0.0 : 4.0);
  }
  m.trajectory = {{2, 2, 0}, {18, 2, 0}};
  m.loop_edges = {{{5, 18, 0}, {15, 18, 0}}};
  const Figure fig = make_map_figure(m);
  ASSERT_TRUE(fig.panels[0].color_bar.has_value());
  EXPECT_DOUBLE_EQ(fig.panels[0].color_bar->lo, 0.0);
  EXPECT_DOUBLE_EQ(fig.panels[0].color_bar->hi, 4.0);
  expect_clean_layout(fig);
  const std::string path = test::tmp_path("map.png");
  ASSERT_TRUE(write_plot(path, fig).ok());
  const Png png(path);
  ASSERT_TRUE(png.ok());
  EXPECT_EQ(png.width(), m.width);
  EXPECT_EQ(png.height(), m.height);
  const PanelLayout L = layout_figure(fig).panels[0];
  EXPECT_LT(distance(png.at(L.to_pixel({10, 10})), viridis(0.0)), 30);      // ground: the low end
  EXPECT_LT(distance(png.at(L.to_pixel({35, 10})), viridis(1.0)), 30);      // roof: the high end
  EXPECT_LT(distance(png.at(L.to_pixel({23.7, 10.7})), kWhite), 30);        // the gap is empty
  EXPECT_LT(distance(png.at(L.to_pixel({10, 2})), Rgb{214, 39, 40}), 60);   // the trajectory on top
  EXPECT_LT(distance(png.at(L.to_pixel({10, 18})), Rgb{255, 0, 255}), 60);  // the loop edge
  EXPECT_GT(L.scale_bar_m, 0.0);
  EXPECT_EQ(L.scale_bar_m, nice_floor(0.2 * (L.x.hi - L.x.lo)));
}

TEST(Plot, NiceTicks) {
  const Axis a = nice_axis(-0.13, 0.92, 6);
  // range 1.05 / 6 = 0.175 -> step 0.2: ticks 0, 0.2, ..., 0.8 with one decimal.
  ASSERT_EQ(a.ticks.size(), 5u);
  EXPECT_EQ(tick_label(a.ticks.front(), a.decimals), "0.0");
  EXPECT_EQ(tick_label(a.ticks[1], a.decimals), "0.2");
  EXPECT_EQ(tick_label(a.ticks.back(), a.decimals), "0.8");
  const Axis tiny = nice_axis(0, 3e-14, 6);  // 5e-15 steps: short labels, not 15 decimals
  EXPECT_EQ(tick_label(tiny.ticks[1], tiny.decimals), "5e-15");
  const Axis flat = nice_axis(5, 5, 6);  // zero range is widened, not divided by
  EXPECT_LT(flat.lo, 5.0);
  EXPECT_GT(flat.hi, 5.0);
  EXPECT_FALSE(flat.ticks.empty());
  EXPECT_EQ(nice_floor(31.2), 20.0);
  EXPECT_EQ(nice_floor(0.07), 0.05);
  EXPECT_EQ(nice_floor(1000), 1000.0);
  EXPECT_EQ(viridis(0), (Rgb{68, 1, 84}));
  EXPECT_EQ(viridis(1), (Rgb{253, 231, 37}));
  EXPECT_EQ(viridis(7), viridis(1));  // clamped
}

}  // namespace
}  // namespace slict::eval
