#include "slict/eval/plot.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>

namespace slict::eval {
namespace {

constexpr Rgb kReferenceColor{40, 40, 40};
constexpr Rgb kEstimateColor{214, 39, 40};
constexpr Rgb kErrorColor{31, 119, 180};

Series top_view(const std::string& name, Rgb color, const std::vector<StampedPose>& poses) {
  Series s{name, color, {}};
  for (const StampedPose& sp : poses) s.points.emplace_back(sp.pose.p.x(), sp.pose.p.y());
  return s;
}

Series error_over_time(const Evaluation& ev) {
  Series s{"ATE translation", kErrorColor, {}};
  if (ev.stamps.empty()) return s;
  const Time t0 = ev.stamps.front();
  for (size_t i = 0; i < ev.stamps.size() && i < ev.ate.translation_errors_m.size(); ++i) {
    s.points.emplace_back((ev.stamps[i] - t0).seconds(), ev.ate.translation_errors_m[i]);
  }
  return s;
}

std::string lower_extension(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

Status write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return make_error(ErrorCode::kIo, path + ": cannot open for writing");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return make_error(ErrorCode::kIo, path + ": write failed");
  return ok_status();
}

}  // namespace

Figure make_figure(const Evaluation& ev) {
  Figure f;
  Panel top;
  top.title = std::string("Top view, aligned (") + to_string(ev.options.align) + ")";
  top.x_label = "x (m)";
  top.y_label = "y (m)";
  top.equal_aspect = true;
  top.series.push_back(top_view("reference", kReferenceColor, ev.ref_all));
  top.series.push_back(top_view("estimate", kEstimateColor, ev.est_all_aligned));
  Panel err;
  err.title = "ATE translation error";
  err.x_label = "time (s)";
  err.y_label = "error (m)";
  err.y_from_zero = true;
  err.series.push_back(error_over_time(ev));
  f.panels = {top, err};
  return f;
}

Status write_plot(const std::string& path, const Figure& figure) {
  const std::string ext = lower_extension(path);
  if (ext == "svg") return write_file(path, render_svg(figure));
  if (ext == "png") {
    auto png = encode_png(render_raster(figure));
    if (!png.ok()) return png.error().wrap(path);
    return write_file(path, *png);
  }
  return make_error(ErrorCode::kInvalidArgument, path + ": plot file must end in .svg or .png");
}

}  // namespace slict::eval
