// The plot files are structurally valid: PNG chunks, CRCs and zlib stream checked with zlib itself;
// SVG tags balance and entities are escaped; the drawing has the estimate's and the reference's colours.
#include <zlib.h>

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "slict/eval/plot.hpp"
#include "test_util.hpp"

namespace slict::eval {
namespace {

uint32_t be32(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<uint8_t>(s[at + k]);
  return v;
}

struct PngContents {
  uint32_t width = 0, height = 0;
  std::string pixels;  // inflated IDAT: height rows of (filter byte + 3 * width)
  std::vector<std::string> chunk_types;
};

/// Parses every chunk, checks each CRC and inflates the IDAT data. Fails the test on any defect.
PngContents parse_png(const std::string& png) {
  PngContents out;
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  std::string idat;
  size_t at = 8;
  while (at + 12 <= png.size()) {
    const uint32_t len = be32(png, at);
    const std::string type = png.substr(at + 4, 4);
    EXPECT_LE(at + 12 + len, png.size());
    const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(png.data() + at + 4), len + 4);
    EXPECT_EQ(be32(png, at + 8 + len), static_cast<uint32_t>(crc)) << "CRC of " << type;
    if (type == "IHDR") {
      EXPECT_EQ(len, 13u);
      out.width = be32(png, at + 8);
      out.height = be32(png, at + 12);
      EXPECT_EQ(png[at + 16], 8);  // bit depth
      EXPECT_EQ(png[at + 17], 2);  // RGB
    }
    if (type == "IDAT") idat += png.substr(at + 8, len);
    out.chunk_types.push_back(type);
    at += 12 + len;
  }
  EXPECT_EQ(at, png.size());
  uLongf size = (3 * out.width + 1) * out.height + 1;  // one spare byte: a longer stream would fill it
  out.pixels.assign(size, '\0');
  EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(out.pixels.data()), &size,
                       reinterpret_cast<const Bytef*>(idat.data()), static_cast<uLong>(idat.size())),
            Z_OK);
  out.pixels.resize(size);
  return out;
}

Evaluation sample_evaluation() {
  const auto ref = test::curve(300);
  std::vector<StampedPose> est = ref;
  for (size_t i = 0; i < est.size(); ++i) est[i].pose.p += Eigen::Vector3d(0.01 * static_cast<double>(i % 40), 0, 0);
  return *evaluate(est, ref, EvalOptions{});
}

size_t count_colour(const PngContents& png, Rgb c) {
  size_t n = 0;
  const size_t row = 3 * png.width + 1;
  for (size_t y = 0; y < png.height; ++y) {
    for (size_t x = 0; x < png.width; ++x) {
      const size_t i = y * row + 1 + 3 * x;
      n += static_cast<uint8_t>(png.pixels[i]) == c.r && static_cast<uint8_t>(png.pixels[i + 1]) == c.g &&
           static_cast<uint8_t>(png.pixels[i + 2]) == c.b;
    }
  }
  return n;
}

TEST(Plot, PngIsValidAndShowsBothTrajectories) {
  const Figure fig = make_figure(sample_evaluation());
  const auto png = encode_png(render_raster(fig));
  ASSERT_TRUE(png.ok()) << png.error().message;
  const PngContents c = parse_png(*png);
  EXPECT_EQ(c.width, static_cast<uint32_t>(fig.width));
  EXPECT_EQ(c.height, static_cast<uint32_t>(fig.height));
  EXPECT_EQ(c.chunk_types, (std::vector<std::string>{"IHDR", "IDAT", "IEND"}));
  ASSERT_EQ(c.pixels.size(), (3 * c.width + 1) * c.height);
  for (size_t y = 0; y < c.height; ++y) EXPECT_EQ(c.pixels[y * (3 * c.width + 1)], 0) << "filter byte of row " << y;
  EXPECT_GT(count_colour(c, fig.panels[0].series[0].color), 500u);  // reference line
  EXPECT_GT(count_colour(c, fig.panels[0].series[1].color), 500u);  // estimate line
  EXPECT_GT(count_colour(c, fig.panels[1].series[0].color), 500u);  // error over time
  EXPECT_GT(count_colour(c, Rgb{0, 0, 0}), 2000u);                   // frames, ticks, digits
}

TEST(Plot, WritesFilesByExtension) {
  const Figure fig = make_figure(sample_evaluation());
  ASSERT_TRUE(write_plot(test::tmp_path("plot.PNG"), fig).ok());
  std::ifstream f(test::tmp_path("plot.PNG"), std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(parse_png(ss.str()).width, static_cast<uint32_t>(fig.width));
  EXPECT_FALSE(write_plot(test::tmp_path("plot.bmp"), fig).ok());
  EXPECT_FALSE(encode_png(Image{2, 2, std::vector<uint8_t>(5)}).ok());
}

/// Checks that tags nest and close, and that '&' only starts an entity. Returns the element count.
size_t check_xml(const std::string& xml) {
  std::vector<std::string> stack;
  size_t elements = 0;
  for (size_t i = 0; i < xml.size(); ++i) {
    if (xml[i] == '&') {
      const size_t semi = xml.find(';', i);
      EXPECT_NE(semi, std::string::npos);
      const std::string ent = xml.substr(i, semi - i + 1);
      EXPECT_TRUE(ent == "&amp;" || ent == "&lt;" || ent == "&gt;" || ent == "&quot;") << ent;
      continue;
    }
    if (xml[i] != '<') continue;
    const size_t end = xml.find('>', i);
    EXPECT_NE(end, std::string::npos);
    const std::string tag = xml.substr(i + 1, end - i - 1);
    i = end;
    if (tag.front() == '?') continue;
    if (tag.front() == '/') {
      EXPECT_FALSE(stack.empty());
      if (stack.empty()) return 0;
      EXPECT_EQ(tag.substr(1), stack.back());
      stack.pop_back();
      continue;
    }
    ++elements;
    if (tag.back() == '/') continue;
    stack.push_back(tag.substr(0, tag.find_first_of(" \n\t")));
  }
  EXPECT_TRUE(stack.empty()) << stack.size() << " unclosed tags";
  return elements;
}

TEST(Plot, SvgTagsBalance) {
  Figure fig = make_figure(sample_evaluation());
  fig.panels[0].title = "x < y & \"z\"";
  const std::string svg = render_svg(fig);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_GT(check_xml(svg), 40u);
  EXPECT_NE(svg.find("x &lt; y &amp; &quot;z&quot;"), std::string::npos);
  EXPECT_EQ(std::count(svg.begin(), svg.end(), '<') - std::count(svg.begin(), svg.end(), '>'), 0);
  // One polyline per series.
  size_t polylines = 0;
  for (size_t at = svg.find("<polyline"); at != std::string::npos; at = svg.find("<polyline", at + 1)) ++polylines;
  EXPECT_EQ(polylines, 3u);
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
}

}  // namespace
}  // namespace slict::eval
