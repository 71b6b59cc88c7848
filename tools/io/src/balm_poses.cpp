#include "slict/io/balm_poses.hpp"

#include <array>
#include <charconv>
#include <fstream>
#include <string_view>

namespace slict::io {

namespace {

Error at_line(const std::string& path, size_t line, const std::string& what) {
  return make_error(ErrorCode::kCorrupt, path + ":" + std::to_string(line) + ": " + what);
}

/// "a,b,c,d," -> 4 numbers (and the text of each).
bool parse_csv4(std::string_view line, double (&out)[4], std::string_view (&text)[4]) {
  for (size_t k = 0; k < 4; ++k) {
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    const auto r = std::from_chars(line.data(), line.data() + line.size(), out[k]);
    if (r.ec != std::errc()) return false;
    text[k] = line.substr(0, static_cast<size_t>(r.ptr - line.data()));
    line.remove_prefix(text[k].size());
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t' || line.front() == '\r')) line.remove_prefix(1);
    if (!line.empty() && line.front() == ',') line.remove_prefix(1);
  }
  while (!line.empty() && (line.front() == ' ' || line.front() == '\r' || line.front() == ',')) line.remove_prefix(1);
  return line.empty();
}

/// Seconds written as "[-]digits[.digits]" to exact nanoseconds (beyond 9 decimals truncated); other
/// forms (exponents) through double.
Time exact_seconds(std::string_view t, double approx) {
  const bool negative = !t.empty() && t.front() == '-';
  if (negative) t.remove_prefix(1);
  const size_t dot = t.find('.');
  const std::string_view whole = t.substr(0, dot);
  std::string_view frac = dot == std::string_view::npos ? std::string_view() : t.substr(dot + 1);
  int64_t sec = 0, ns = 0;
  const auto a = std::from_chars(whole.data(), whole.data() + whole.size(), sec);
  if (a.ec != std::errc() || a.ptr != whole.data() + whole.size() || whole.size() > 12 ||
      frac.find_first_not_of("0123456789") != std::string_view::npos) {
    return Time::from_seconds(approx);
  }
  for (size_t i = 0; i < 9; ++i) ns = ns * 10 + (i < frac.size() ? frac[i] - '0' : 0);
  const int64_t total = sec * 1000000000 + ns;
  return Time::from_ns(negative ? -total : total);
}

}  // namespace

Result<std::vector<StampedPose>> read_balm_poses(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(ErrorCode::kNotFound, path + ": cannot open for reading");
  std::vector<std::array<double, 4>> rows;
  std::vector<size_t> row_lines;
  std::vector<Time> stamps;
  std::string line;
  size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    double v[4];
    std::string_view text[4];
    if (!parse_csv4(line, v, text)) return at_line(path, line_no, "expected 4 comma-separated numbers");
    rows.push_back({v[0], v[1], v[2], v[3]});
    row_lines.push_back(line_no);
    if (rows.size() % 4 == 0 && (rows.back()[0] != 0 || rows.back()[1] != 0 || rows.back()[2] != 0)) {
      return at_line(path, line_no, "the 4th line of a pose must be 0,0,0,<time>");
    }
    if (rows.size() % 4 == 0) stamps.push_back(exact_seconds(text[3], v[3]));
  }
  if (rows.size() % 4 != 0) {
    return make_error(ErrorCode::kTruncated, path + ": " + std::to_string(rows.size()) + " lines, not a multiple of 4");
  }
  std::vector<StampedPose> poses;
  for (size_t k = 0; k < rows.size(); k += 4) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) T(r, c) = rows[k + static_cast<size_t>(r)][static_cast<size_t>(c)];
    }
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-3) {
      return at_line(path, row_lines[k], "pose " + std::to_string(k / 4) + " has no rotation matrix in its first 3 columns");
    }
    poses.push_back({stamps[k / 4], Pose::from_matrix(T)});
  }
  return poses;
}

}  // namespace slict::io
