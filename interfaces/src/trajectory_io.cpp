// TUM and KITTI trajectory files (see trajectory_io.hpp for the rules).
#include "slict/interfaces/trajectory_io.hpp"

#include <Eigen/SVD>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

namespace slict {
namespace {

constexpr int64_t kNsPerSecond = 1000000000;
constexpr double kMinQuaternionNorm = 1e-6;
constexpr double kMaxRotationDefect = 1e-3;  // ||R^T R - I||_F allowed in a KITTI row

/// 'text' — built by append: GCC 12 at -O3 warns falsely (-Wrestrict) on "'" + std::string(...).
std::string quote(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '\'';
  out.append(text);
  out += '\'';
  return out;
}

const char* format_name(TrajectoryFormat format) { return format == TrajectoryFormat::kTum ? "TUM" : "KITTI"; }
size_t field_count(TrajectoryFormat format) { return format == TrajectoryFormat::kTum ? 8 : 12; }

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

bool is_skipped(const std::vector<std::string_view>& fields) { return fields.empty() || fields[0].front() == '#'; }

/// Calls `on_line(line_number, fields)` for every data line of `text`; stops at its first error.
template <class F>
Status for_each_data_line(std::string_view text, F&& on_line) {
  size_t line_number = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    ++line_number;
    const auto fields = split_fields(text.substr(pos, end - pos));
    pos = end + 1;
    if (is_skipped(fields)) continue;
    SLICT_RETURN_IF_ERROR(on_line(line_number, fields));
  }
  return ok_status();
}

Error line_error(const std::string& source, size_t line, const std::string& what) {
  return make_error(ErrorCode::kCorrupt, source + ":" + std::to_string(line) + ": " + what);
}

Result<double> parse_finite(std::string_view field) {
  double value = 0;
  const char* first = field.data();
  const char* last = field.data() + field.size();
  if (first != last && *first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec != std::errc() || ptr != last) {
    return make_error(ErrorCode::kCorrupt, quote(field) + " is not a number");
  }
  if (!std::isfinite(value)) return make_error(ErrorCode::kCorrupt, quote(field) + " is not finite");
  return value;
}

/// Parses fields[first .. first+n) as finite doubles.
template <size_t N>
Result<std::array<double, N>> parse_numbers(const std::vector<std::string_view>& fields, size_t first) {
  std::array<double, N> values{};
  for (size_t i = 0; i < N; ++i) {
    auto v = parse_finite(fields[first + i]);
    if (!v.ok()) return v.error().wrap("field " + std::to_string(first + i + 1));
    values[i] = *v;
  }
  return values;
}

Result<Pose> tum_pose(const std::array<double, 7>& v) {
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // Eigen order (w, x, y, z); TUM order qx qy qz qw
  if (q.norm() < kMinQuaternionNorm) {
    return make_error(ErrorCode::kCorrupt, "quaternion norm " + std::to_string(q.norm()) + " is (near) zero");
  }
  return Pose(q.normalized(), Eigen::Vector3d(v[0], v[1], v[2]));
}

/// Nearest rotation to R (polar decomposition by SVD), after checking R is close to one.
Result<Eigen::Matrix3d> project_to_rotation(const Eigen::Matrix3d& R) {
  const double defect = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (!(defect <= kMaxRotationDefect) || R.determinant() <= 0) {
    std::ostringstream os;
    os << "rotation block is not a rotation (||R^T R - I|| = " << defect << ", det = " << R.determinant() << ")";
    return make_error(ErrorCode::kCorrupt, os.str());
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return Eigen::Matrix3d(svd.matrixU() * svd.matrixV().transpose());
}

Result<Pose> kitti_pose(const std::array<double, 12>& v) {
  Eigen::Matrix3d R;
  R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
  SLICT_ASSIGN_OR_RETURN(const Eigen::Matrix3d R_clean, project_to_rotation(R));
  return Pose(Eigen::Quaterniond(R_clean).normalized(), Eigen::Vector3d(v[3], v[7], v[11]));
}

Result<StampedPose> parse_pose_line(const std::vector<std::string_view>& fields, TrajectoryFormat format,
                                    int64_t index) {
  if (format == TrajectoryFormat::kTum) {
    SLICT_ASSIGN_OR_RETURN(const Time stamp, parse_time_seconds(fields[0]));
    SLICT_ASSIGN_OR_RETURN(const auto values, parse_numbers<7>(fields, 1));
    SLICT_ASSIGN_OR_RETURN(const Pose pose, tum_pose(values));
    return StampedPose{stamp, pose};
  }
  SLICT_ASSIGN_OR_RETURN(const auto values, parse_numbers<12>(fields, 0));
  SLICT_ASSIGN_OR_RETURN(const Pose pose, kitti_pose(values));
  return StampedPose{Time::from_ns(index), pose};
}

Result<std::string> read_file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kNotFound, path + ": cannot open for reading");
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) return make_error(ErrorCode::kIo, path + ": read failed");
  return os.str();
}

void append_double(std::string& out, double value) {
  std::array<char, 32> buf{};
  const auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  out.append(buf.data(), ec == std::errc() ? ptr : buf.data());
}

bool pose_is_finite(const Pose& pose) { return pose.p.allFinite() && pose.q.coeffs().allFinite(); }

void append_tum_line(std::string& out, const StampedPose& sp) {
  out += format_time_seconds(sp.stamp);
  const Eigen::Quaterniond& q = sp.pose.q;
  for (const double v : {sp.pose.p.x(), sp.pose.p.y(), sp.pose.p.z(), q.x(), q.y(), q.z(), q.w()}) {
    out += ' ';
    append_double(out, v);
  }
  out += '\n';
}

void append_kitti_line(std::string& out, const StampedPose& sp) {
  const Eigen::Matrix3d R = sp.pose.q.normalized().toRotationMatrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (r != 0 || c != 0) out += ' ';
      append_double(out, c < 3 ? R(r, c) : sp.pose.p(r));
    }
  }
  out += '\n';
}

/// Decimal mantissa digits and power of ten of a number's text: value = digits * 10^exponent.
struct Decimal {
  bool negative = false;
  std::string digits;
  int exponent = 0;
};

Result<int> parse_exponent(std::string_view text) {
  int value = 0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec != std::errc() || ptr != last || value < -400 || value > 400) {
    return make_error(ErrorCode::kCorrupt, "bad exponent " + quote(text));
  }
  return value;
}

Result<Decimal> parse_decimal(std::string_view text) {
  Decimal d;
  size_t i = 0;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) d.negative = text[i++] == '-';
  bool seen_point = false;
  for (; i < text.size() && text[i] != 'e' && text[i] != 'E'; ++i) {
    const char c = text[i];
    if (c == '.' && !seen_point) {
      seen_point = true;
    } else if (c >= '0' && c <= '9') {
      d.digits += c;
      if (seen_point) --d.exponent;
    } else {
      return make_error(ErrorCode::kCorrupt, quote(text) + " is not a decimal time");
    }
  }
  if (d.digits.empty()) return make_error(ErrorCode::kCorrupt, quote(text) + " is not a decimal time");
  if (i < text.size()) {
    SLICT_ASSIGN_OR_RETURN(const int e, parse_exponent(text.substr(i + 1)));
    d.exponent += e;
  }
  return d;
}

}  // namespace

Result<Time> parse_time_seconds(std::string_view text) {
  SLICT_ASSIGN_OR_RETURN(Decimal d, parse_decimal(text));
  int shift = d.exponent + 9;  // ns = digits * 10^shift
  // Digits past the nanosecond are dropped, the first of them rounds (half away from zero).
  size_t keep = d.digits.size();
  bool round_up = false;
  if (shift < 0) {
    const size_t drop = static_cast<size_t>(-shift);
    keep = drop >= d.digits.size() ? 0 : d.digits.size() - drop;
    round_up = drop <= d.digits.size() && d.digits[keep] >= '5';
    shift = 0;
  }
  constexpr int64_t kMax = std::numeric_limits<int64_t>::max();
  int64_t ns = 0;
  const auto push_digit = [&ns](int digit) {
    if (ns > (kMax - digit) / 10) return false;
    ns = ns * 10 + digit;
    return true;
  };
  bool fits = true;
  for (size_t k = 0; k < keep && fits; ++k) fits = push_digit(d.digits[k] - '0');
  for (int k = 0; k < shift && fits; ++k) fits = ns == 0 || push_digit(0);
  if (fits && round_up) {
    if (ns < kMax) {
      ++ns;
    } else {
      fits = false;
    }
  }
  if (!fits) return make_error(ErrorCode::kCorrupt, "time " + quote(text) + " overflows int64 ns");
  return Time::from_ns(d.negative ? -ns : ns);
}

std::string format_time_seconds(Time t) {
  const int64_t ns = t.ns();
  // |INT64_MIN| does not fit int64; go through uint64 for the magnitude.
  const uint64_t magnitude = ns < 0 ? uint64_t(0) - static_cast<uint64_t>(ns) : static_cast<uint64_t>(ns);
  const uint64_t sec = magnitude / uint64_t(kNsPerSecond);
  std::string frac = std::to_string(magnitude % uint64_t(kNsPerSecond));
  frac.insert(0, 9 - frac.size(), '0');
  std::string out = ns < 0 ? "-" : "";
  out += std::to_string(sec);
  out += '.';
  out += frac;
  return out;
}

Result<std::vector<StampedPose>> parse_trajectory(std::string_view text, TrajectoryFormat format,
                                                  const std::string& source_name,
                                                  const std::vector<Time>* kitti_times) {
  std::vector<StampedPose> poses;
  const size_t expected = field_count(format);
  SLICT_RETURN_IF_ERROR(for_each_data_line(text, [&](size_t line, const std::vector<std::string_view>& fields) -> Status {
    if (fields.size() != expected) {
      return line_error(source_name, line,
                        std::string(format_name(format)) + " line has " + std::to_string(fields.size()) +
                            " fields, expected " + std::to_string(expected));
    }
    auto sp = parse_pose_line(fields, format, static_cast<int64_t>(poses.size()));
    if (!sp.ok()) return line_error(source_name, line, sp.error().message);
    poses.push_back(*sp);
    return ok_status();
  }));
  if (format == TrajectoryFormat::kKitti && kitti_times != nullptr) {
    if (kitti_times->size() != poses.size()) {
      return make_error(ErrorCode::kInvalidArgument, source_name + ": " + std::to_string(poses.size()) +
                                                         " KITTI poses but " + std::to_string(kitti_times->size()) +
                                                         " times");
    }
    for (size_t i = 0; i < poses.size(); ++i) poses[i].stamp = (*kitti_times)[i];
  }
  return poses;
}

Result<std::vector<StampedPose>> read_trajectory(const std::string& path, TrajectoryFormat format,
                                                 const std::vector<Time>* kitti_times) {
  SLICT_ASSIGN_OR_RETURN(const std::string text, read_file_text(path));
  return parse_trajectory(text, format, path, kitti_times);
}

Result<std::string> format_trajectory(const std::vector<StampedPose>& poses, TrajectoryFormat format) {
  std::string out;
  out.reserve(poses.size() * 120);
  for (size_t i = 0; i < poses.size(); ++i) {
    if (!pose_is_finite(poses[i].pose)) {
      return make_error(ErrorCode::kInvalidArgument, "pose " + std::to_string(i) + " has a non-finite value");
    }
    if (format == TrajectoryFormat::kTum) {
      append_tum_line(out, poses[i]);
    } else {
      append_kitti_line(out, poses[i]);
    }
  }
  return out;
}

Status write_trajectory(const std::string& path, const std::vector<StampedPose>& poses, TrajectoryFormat format) {
  auto text = format_trajectory(poses, format);
  if (!text.ok()) return text.error().wrap(path);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return make_error(ErrorCode::kIo, path + ": cannot open for writing");
  out.write(text->data(), static_cast<std::streamsize>(text->size()));
  out.close();
  if (!out) return make_error(ErrorCode::kIo, path + ": write failed");
  return ok_status();
}

Result<TrajectoryStream> TrajectoryStream::open(const std::string& path, TrajectoryFormat format) {
  TrajectoryStream s;
  s.file_.reset(std::fopen(path.c_str(), "wb"));
  if (!s.file_) return make_error(ErrorCode::kIo, path + ": cannot open for writing");
  s.path_ = path;
  s.format_ = format;
  return s;
}

Status TrajectoryStream::append(const StampedPose& pose) {
  if (!file_) return make_error(ErrorCode::kIo, "trajectory stream: not open");
  if (!pose_is_finite(pose.pose)) {
    return make_error(ErrorCode::kInvalidArgument,
                      path_ + ": the pose stamped " + pose.stamp.to_string() + " has a non-finite value; left out");
  }
  std::string line;
  if (format_ == TrajectoryFormat::kTum) {
    append_tum_line(line, pose);
  } else {
    append_kitti_line(line, pose);
  }
  if (std::fwrite(line.data(), 1, line.size(), file_.get()) != line.size() || std::fflush(file_.get()) != 0) {
    return make_error(ErrorCode::kIo, path_ + ": write failed");
  }
  ++written_;
  return ok_status();
}

Result<TrajectoryFormat> parse_trajectory_format(const std::string& name) {
  if (name == "tum") return TrajectoryFormat::kTum;
  if (name == "kitti") return TrajectoryFormat::kKitti;
  return make_error(ErrorCode::kInvalidArgument, "unknown trajectory format " + quote(name) + " (expected tum or kitti)");
}

Result<TrajectoryFormat> detect_trajectory_format(const std::string& path) {
  SLICT_ASSIGN_OR_RETURN(const std::string text, read_file_text(path));
  size_t line_number = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++line_number;
    const size_t count = split_fields(std::string_view(text).substr(pos, end - pos)).size();
    const bool skipped = count == 0 || text[text.find_first_not_of(" \t\r", pos)] == '#';
    pos = end + 1;
    if (skipped) continue;
    if (count == 8) return TrajectoryFormat::kTum;
    if (count == 12) return TrajectoryFormat::kKitti;
    return line_error(path, line_number, std::to_string(count) + " fields: neither TUM (8) nor KITTI (12)");
  }
  return make_error(ErrorCode::kCorrupt, path + ": no data line to detect the format from");
}

Result<std::vector<Time>> read_time_list(const std::string& path) {
  SLICT_ASSIGN_OR_RETURN(const std::string text, read_file_text(path));
  std::vector<Time> times;
  SLICT_RETURN_IF_ERROR(for_each_data_line(text, [&](size_t line, const std::vector<std::string_view>& fields) -> Status {
    if (fields.size() != 1) {
      return line_error(path, line, "time list line has " + std::to_string(fields.size()) + " fields, expected 1");
    }
    auto t = parse_time_seconds(fields[0]);
    if (!t.ok()) return line_error(path, line, t.error().message);
    times.push_back(*t);
    return ok_status();
  }));
  return times;
}

}  // namespace slict
