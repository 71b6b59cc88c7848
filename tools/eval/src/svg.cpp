// SVG rendering of a Figure (see figure.hpp for the shared layout).
#include <cstdio>
#include <sstream>

#include "slict/eval/plot.hpp"

namespace slict::eval {
namespace {

std::string escape_xml(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string color(Rgb c) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "#%02x%02x%02x", unsigned{c.r}, unsigned{c.g}, unsigned{c.b});
  return buf;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", v);
  return buf;
}

void text(std::ostringstream& os, double x, double y, const std::string& s, const char* anchor, int size = 12,
          bool rotate = false) {
  os << "<text x=\"" << num(x) << "\" y=\"" << num(y) << "\" font-size=\"" << size << "\" text-anchor=\"" << anchor
     << "\"";
  if (rotate) os << " transform=\"rotate(-90 " << num(x) << " " << num(y) << ")\"";
  os << ">" << escape_xml(s) << "</text>\n";
}

void axes(std::ostringstream& os, const Panel& panel, const PanelLayout& L) {
  os << "<rect x=\"" << num(L.x0) << "\" y=\"" << num(L.y0) << "\" width=\"" << num(L.x1 - L.x0) << "\" height=\""
     << num(L.y1 - L.y0) << "\" fill=\"none\" stroke=\"#000000\"/>\n";
  for (const double t : L.x.ticks) {
    const double u = L.to_pixel({t, L.y.lo}).x();
    os << "<line x1=\"" << num(u) << "\" y1=\"" << num(L.y1) << "\" x2=\"" << num(u) << "\" y2=\"" << num(L.y1 + 5)
       << "\" stroke=\"#000000\"/>\n";
    text(os, u, L.y1 + 19, tick_label(t, L.x.decimals), "middle");
  }
  for (const double t : L.y.ticks) {
    const double v = L.to_pixel({L.x.lo, t}).y();
    os << "<line x1=\"" << num(L.x0 - 5) << "\" y1=\"" << num(v) << "\" x2=\"" << num(L.x0) << "\" y2=\"" << num(v)
       << "\" stroke=\"#000000\"/>\n";
    text(os, L.x0 - 8, v + 4, tick_label(t, L.y.decimals), "end");
  }
  text(os, 0.5 * (L.x0 + L.x1), L.y0 - 14, panel.title, "middle", 15);
  text(os, 0.5 * (L.x0 + L.x1), L.y1 + 42, panel.x_label, "middle");
  text(os, L.x0 - 60, 0.5 * (L.y0 + L.y1), panel.y_label, "middle", 12, true);
}

void series(std::ostringstream& os, const Series& s, const PanelLayout& L, size_t index) {
  os << "<polyline fill=\"none\" stroke=\"" << color(s.color) << "\" stroke-width=\"1.5\" points=\"";
  for (const Eigen::Vector2d& p : s.points) {
    const Eigen::Vector2d px = L.to_pixel(p);
    os << num(px.x()) << "," << num(px.y()) << " ";
  }
  os << "\"/>\n";
  const double ly = L.y0 + 16 + 16 * static_cast<double>(index);
  os << "<line x1=\"" << num(L.x0 + 10) << "\" y1=\"" << num(ly) << "\" x2=\"" << num(L.x0 + 30) << "\" y2=\""
     << num(ly) << "\" stroke=\"" << color(s.color) << "\" stroke-width=\"2\"/>\n";
  text(os, L.x0 + 36, ly + 4, s.name, "start");
}

}  // namespace

std::string render_svg(const Figure& figure) {
  std::ostringstream os;
  os << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
     << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << figure.width << "\" height=\"" << figure.height
     << "\" viewBox=\"0 0 " << figure.width << " " << figure.height << "\" font-family=\"sans-serif\">\n"
     << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  const std::vector<PanelLayout> layouts = layout_figure(figure);
  for (size_t i = 0; i < figure.panels.size(); ++i) {
    os << "<g>\n";
    axes(os, figure.panels[i], layouts[i]);
    for (size_t k = 0; k < figure.panels[i].series.size(); ++k) series(os, figure.panels[i].series[k], layouts[i], k);
    os << "</g>\n";
  }
  os << "</svg>\n";
  return os.str();
}

}  // namespace slict::eval
