// KITTI raw text files: timestamps (read as UTC), OXTS lines and calib_imu_to_velo.txt.
#include "kitti_text.hpp"

#include <charconv>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace slict::io {
namespace {

Error line_error(const std::string& path, size_t line, const std::string& what) {
  return make_error(ErrorCode::kCorrupt, path + ":" + std::to_string(line) + ": " + what);
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    start = end + 1;
  }
  while (!lines.empty() && lines.back().find_first_not_of(" \t") == std::string::npos) lines.pop_back();
  return lines;
}

/// Whitespace-separated numbers; nullopt-like error text in `bad` for the first token that is not one.
bool parse_numbers(const std::string& text, std::vector<double>& out, std::string& bad) {
  const char* p = text.data();
  const char* end = p + text.size();
  while (p < end) {
    while (p < end && (*p == ' ' || *p == '\t')) ++p;
    if (p == end) break;
    const char* token_end = p;
    while (token_end < end && *token_end != ' ' && *token_end != '\t') ++token_end;
    double v = 0;
    const auto [ptr, ec] = std::from_chars(p, token_end, v);
    if (ec != std::errc() || ptr != token_end) {
      bad = std::string(p, token_end);
      return false;
    }
    out.push_back(v);
    p = token_end;
  }
  return true;
}

/// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's days_from_civil).
int64_t days_from_civil(int64_t y, int64_t m, int64_t d) {
  y -= m <= 2 ? 1 : 0;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const int64_t yoe = y - era * 400;
  const int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

bool read_digits(const std::string& s, size_t pos, size_t n, int64_t& value) {
  if (pos + n > s.size()) return false;
  value = 0;
  for (size_t i = pos; i < pos + n; ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
    value = value * 10 + (s[i] - '0');
  }
  return true;
}

bool is_leap(int64_t y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

int64_t days_in_month(int64_t y, int64_t m) {
  static const int64_t days[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && is_leap(y) ? 29 : days[m - 1];
}

}  // namespace

std::string kitti_file_name(size_t index, const std::string& ext) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%010zu", index);
  return buf + ext;
}

Result<Time> parse_kitti_timestamp(const std::string& text) {
  std::string s = text;
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.pop_back();
  int64_t Y = 0, M = 0, D = 0, h = 0, m = 0, sec = 0;
  const bool shape = s.size() >= 19 && s[4] == '-' && s[7] == '-' && s[10] == ' ' && s[13] == ':' && s[16] == ':';
  if (!shape || !read_digits(s, 0, 4, Y) || !read_digits(s, 5, 2, M) || !read_digits(s, 8, 2, D) ||
      !read_digits(s, 11, 2, h) || !read_digits(s, 14, 2, m) || !read_digits(s, 17, 2, sec)) {
    return make_error(ErrorCode::kCorrupt, "'" + s + "' is not YYYY-MM-DD HH:MM:SS[.fraction]");
  }
  if (M < 1 || M > 12 || D < 1 || D > days_in_month(Y, M) || h > 23 || m > 59 || sec > 60) {
    return make_error(ErrorCode::kCorrupt, "'" + s + "' has a field out of range");
  }
  int64_t frac_ns = 0;
  if (s.size() > 19) {
    const size_t digits = s.size() - 20;
    if (s[19] != '.' || digits == 0 || digits > 9 || !read_digits(s, 20, digits, frac_ns)) {
      return make_error(ErrorCode::kCorrupt, "'" + s + "' has a bad fraction (1 to 9 digits after '.')");
    }
    for (size_t i = digits; i < 9; ++i) frac_ns *= 10;
  }
  const int64_t seconds = days_from_civil(Y, M, D) * 86400 + h * 3600 + m * 60 + sec;
  return Time::from_sec_nsec(seconds, frac_ns);
}

Result<std::string> read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kNotFound, path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return make_error(ErrorCode::kIo, path + ": read failed");
  return ss.str();
}

Result<std::vector<Time>> read_kitti_timestamps(const std::string& path) {
  SLICT_ASSIGN_OR_RETURN(const std::string text, read_text_file(path));
  const std::vector<std::string> lines = split_lines(text);
  std::vector<Time> times;
  times.reserve(lines.size());
  for (size_t i = 0; i < lines.size(); ++i) {
    Result<Time> t = parse_kitti_timestamp(lines[i]);
    if (!t.ok()) return line_error(path, i + 1, t.error().message);
    times.push_back(*t);
  }
  return times;
}

Result<OxtsRecord> read_oxts_file(const std::string& path) {
  SLICT_ASSIGN_OR_RETURN(const std::string text, read_text_file(path));
  const std::vector<std::string> lines = split_lines(text);
  if (lines.empty()) return line_error(path, 1, "empty; expected one line of 30 numbers");
  if (lines.size() > 1) return line_error(path, 2, "expected one line of 30 numbers, found more lines");
  std::vector<double> v;
  std::string bad;
  if (!parse_numbers(lines[0], v, bad)) return line_error(path, 1, "'" + bad + "' is not a number");
  if (v.size() != OxtsRecord::kCount) {
    return line_error(path, 1, "expected 30 numbers, found " + std::to_string(v.size()));
  }
  OxtsRecord r;
  std::copy(v.begin(), v.end(), r.values.begin());
  return r;
}

Result<KittiCalibration> read_kitti_calibration(const std::string& path) {
  SLICT_ASSIGN_OR_RETURN(const std::string text, read_text_file(path));
  const std::vector<std::string> lines = split_lines(text);
  KittiCalibration calib;
  bool have_R = false, have_T = false;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string& line = lines[i];
    const size_t colon = line.find(':');
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (colon == std::string::npos) return line_error(path, i + 1, "expected 'key: values'");
    const std::string key = line.substr(0, colon);
    const std::string rest = line.substr(colon + 1);
    if (key == "calib_time") {
      calib.calib_time = rest.substr(std::min(rest.find_first_not_of(' '), rest.size()));
      continue;
    }
    if (key != "R" && key != "T") continue;  // other keys (delta_f, delta_c in some files) are not used
    std::vector<double> v;
    std::string bad;
    if (!parse_numbers(rest, v, bad)) return line_error(path, i + 1, key + ": '" + bad + "' is not a number");
    const size_t want = key == "R" ? 9 : 3;
    if (v.size() != want) {
      return line_error(path, i + 1, key + ": expected " + std::to_string(want) + " numbers, found " + std::to_string(v.size()));
    }
    if (key == "R") {
      std::copy(v.begin(), v.end(), calib.R.begin());
      have_R = true;
    } else {
      std::copy(v.begin(), v.end(), calib.T.begin());
      have_T = true;
    }
  }
  if (!have_R || !have_T) {
    return make_error(ErrorCode::kCorrupt, path + ": missing the " + std::string(have_R ? "T" : "R") + " line");
  }
  return calib;
}

}  // namespace slict::io
