// PointCloud2 field helpers shared by the decoder and the writer, and the decode statistics text.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "slict/msgs/cloud_decode.hpp"
#include "slict/msgs/cloud_fields.hpp"

namespace slict::msgs {
namespace detail {
namespace {

template <class T>
T clamp_round(double v) {
  if (std::isnan(v)) return T{0};
  const double lo = static_cast<double>(std::numeric_limits<T>::min());
  const double hi = static_cast<double>(std::numeric_limits<T>::max());
  return static_cast<T>(std::clamp(std::round(v), lo, hi));
}

}  // namespace

void write_value(uint8_t* p, uint8_t type, double v, bool swap) {
  switch (type) {
    case PointFieldMsg::kInt8: store<int8_t>(p, clamp_round<int8_t>(v), false); return;
    case PointFieldMsg::kUint8: store<uint8_t>(p, clamp_round<uint8_t>(v), false); return;
    case PointFieldMsg::kInt16: store<int16_t>(p, clamp_round<int16_t>(v), swap); return;
    case PointFieldMsg::kUint16: store<uint16_t>(p, clamp_round<uint16_t>(v), swap); return;
    case PointFieldMsg::kInt32: store<int32_t>(p, clamp_round<int32_t>(v), swap); return;
    case PointFieldMsg::kUint32: store<uint32_t>(p, clamp_round<uint32_t>(v), swap); return;
    case PointFieldMsg::kFloat32: store<float>(p, static_cast<float>(v), swap); return;
    case PointFieldMsg::kFloat64: store<double>(p, v, swap); return;
    default: return;
  }
}

void finish_point_stats(const std::vector<Point>& points, CloudDecodeStats& stats) {
  if (points.empty()) return;
  int32_t lo = points.front().dt_ns, hi = lo;
  std::vector<uint8_t> seen;
  uint32_t rings = 0;
  for (const Point& p : points) {
    lo = std::min(lo, p.dt_ns);
    hi = std::max(hi, p.dt_ns);
    if (p.ring == Point::kNoRing) continue;
    if (seen.empty()) seen.assign(65535, 0);
    if (seen[p.ring] == 0) {
      seen[p.ring] = 1;
      ++rings;
    }
  }
  stats.time_min = Duration::nanoseconds(lo);
  stats.time_max = Duration::nanoseconds(hi);
  stats.rings = rings;
}

const PointFieldMsg* find_field(const std::vector<PointFieldMsg>& fields, const std::string& name) {
  for (const PointFieldMsg& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

}  // namespace detail

uint32_t datatype_size(uint8_t datatype) {
  switch (datatype) {
    case PointFieldMsg::kInt8:
    case PointFieldMsg::kUint8: return 1;
    case PointFieldMsg::kInt16:
    case PointFieldMsg::kUint16: return 2;
    case PointFieldMsg::kInt32:
    case PointFieldMsg::kUint32:
    case PointFieldMsg::kFloat32: return 4;
    case PointFieldMsg::kFloat64: return 8;
    default: return 0;
  }
}

std::string datatype_name(uint8_t datatype) {
  switch (datatype) {
    case PointFieldMsg::kInt8: return "int8";
    case PointFieldMsg::kUint8: return "uint8";
    case PointFieldMsg::kInt16: return "int16";
    case PointFieldMsg::kUint16: return "uint16";
    case PointFieldMsg::kInt32: return "int32";
    case PointFieldMsg::kUint32: return "uint32";
    case PointFieldMsg::kFloat32: return "float32";
    case PointFieldMsg::kFloat64: return "float64";
    default: {
      std::string out = "datatype ";
      out += std::to_string(datatype);
      return out;
    }
  }
}

std::string describe_fields(const PointCloud2Msg& msg) {
  // Built by append: GCC 12 at -O3 warns falsely (-Wrestrict) on "x" + std::string(...).
  std::string out;
  constexpr size_t kMaxFields = 32;  // a hostile message may list thousands
  for (size_t i = 0; i < msg.fields.size() && i < kMaxFields; ++i) {
    const PointFieldMsg& f = msg.fields[i];
    if (!out.empty()) out += ' ';
    out.append(f.name, 0, 64);
    if (f.name.size() > 64) out += "...";
    out += ':';
    out += datatype_name(f.datatype);
    if (f.count != 1) {
      out += '[';
      out += std::to_string(f.count);
      out += ']';
    }
    out += '@';
    out += std::to_string(f.offset);
  }
  if (msg.fields.size() > kMaxFields) {
    out += " ... (";
    out += std::to_string(msg.fields.size());
    out += " fields)";
  }
  if (msg.fields.empty()) out = "none";
  out += " (point_step ";
  out += std::to_string(msg.point_step);
  out += msg.is_bigendian ? ", big-endian)" : ")";
  return out;
}

void CloudDecodeStats::add_counts(const CloudDecodeStats& o) {
  input_points += o.input_points;
  kept += o.kept;
  dropped_nan += o.dropped_nan;
  dropped_zero += o.dropped_zero;
  dropped_range += o.dropped_range;
  bad_ring += o.bad_ring;
}

std::string CloudDecodeStats::to_string() const {
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "%llu in, %llu kept, %llu nan, %llu zero, %llu range, %llu bad ring; time %s%s%s span %.6f s",
                static_cast<unsigned long long>(input_points), static_cast<unsigned long long>(kept),
                static_cast<unsigned long long>(dropped_nan), static_cast<unsigned long long>(dropped_zero),
                static_cast<unsigned long long>(dropped_range), static_cast<unsigned long long>(bad_ring),
                time_field.empty() ? "" : time_field.c_str(), time_field.empty() ? "" : " ", ("(" + time_convention + ")").c_str(),
                time_span().seconds());
  return buf;
}

}  // namespace slict::msgs
