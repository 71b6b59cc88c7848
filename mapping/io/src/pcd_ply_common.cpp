#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "pcd_ply_detail.hpp"

namespace slict::mapping {

size_t scalar_size(ScalarType t) {
  switch (t) {
    case ScalarType::kInt8:
    case ScalarType::kUInt8: return 1;
    case ScalarType::kInt16:
    case ScalarType::kUInt16: return 2;
    case ScalarType::kInt32:
    case ScalarType::kUInt32:
    case ScalarType::kFloat32: return 4;
    case ScalarType::kInt64:
    case ScalarType::kUInt64:
    case ScalarType::kFloat64: return 8;
  }
  return 0;
}

const char* to_string(ScalarType t) {
  switch (t) {
    case ScalarType::kInt8: return "int8";
    case ScalarType::kUInt8: return "uint8";
    case ScalarType::kInt16: return "int16";
    case ScalarType::kUInt16: return "uint16";
    case ScalarType::kInt32: return "int32";
    case ScalarType::kUInt32: return "uint32";
    case ScalarType::kInt64: return "int64";
    case ScalarType::kUInt64: return "uint64";
    case ScalarType::kFloat32: return "float32";
    case ScalarType::kFloat64: return "float64";
  }
  return "?";
}

namespace point_file {
std::string quote(std::string_view text);
}  // namespace point_file
using point_file::quote;

const PointField* PointTable::find(std::string_view name) const {
  for (const PointField& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

PointField& PointTable::add(std::string name, ScalarType type) {
  const size_t n = size();
  fields.push_back(PointField{std::move(name), type, std::vector<double>(n, 0.0)});
  return fields.back();
}

Status PointTable::check() const {
  for (size_t i = 0; i < fields.size(); ++i) {
    const PointField& f = fields[i];
    if (f.name.empty() || f.name.find_first_of(" \t\r\n") != std::string::npos) {
      return make_error(ErrorCode::kInvalidArgument, "field " + std::to_string(i) + ": name " + quote(f.name) +
                                                         " is empty or has whitespace");
    }
    if (f.values.size() != fields.front().values.size()) {
      return make_error(ErrorCode::kInvalidArgument,
                        "field " + quote(f.name) + " has " + std::to_string(f.values.size()) + " values, field " +
                            quote(fields.front().name) + " has " + std::to_string(fields.front().values.size()));
    }
  }
  // Duplicates by sorting (a PCD point may hold thousands of columns): the first name seen twice.
  std::vector<size_t> order(fields.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return fields[a].name != fields[b].name ? fields[a].name < fields[b].name : a < b;
  });
  size_t first = fields.size();
  for (size_t k = 1; k < order.size(); ++k) {
    if (fields[order[k]].name == fields[order[k - 1]].name) first = std::min(first, order[k]);
  }
  if (first < fields.size()) {
    return make_error(ErrorCode::kInvalidArgument, "field " + quote(fields[first].name) + " appears twice");
  }
  return ok_status();
}

namespace point_file {

Result<std::string> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kNotFound, path + ": cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return make_error(ErrorCode::kIo, path + ": read failed");
  return ss.str();
}

Status write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return make_error(ErrorCode::kIo, path + ": cannot open for writing");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return make_error(ErrorCode::kIo, path + ": write failed");
  return ok_status();
}

std::vector<std::string_view> split_words(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

bool parse_count(std::string_view w, uint64_t& out) {
  const auto r = std::from_chars(w.data(), w.data() + w.size(), out);
  return r.ec == std::errc() && r.ptr == w.data() + w.size();
}

bool parse_number(std::string_view w, double& out) {
  if (!w.empty() && w.front() == '+') w.remove_prefix(1);
  const auto r = std::from_chars(w.data(), w.data() + w.size(), out);
  return r.ec == std::errc() && r.ptr == w.data() + w.size();
}

namespace {

template <class T>
T load_as(const unsigned char* p, bool big_endian) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

template <class T>
void store_as(T v, std::string& out) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

template <class T>
bool store_int(double v, std::string& out) {
  if (!(v == std::floor(v))) return false;  // NaN and fractions
  if (v < static_cast<double>(std::numeric_limits<T>::min()) || v >= std::ldexp(1.0, std::numeric_limits<T>::digits)) {
    return false;
  }
  store_as<T>(static_cast<T>(v), out);
  return true;
}

}  // namespace

double load_scalar(const unsigned char* p, ScalarType t, bool be) {
  switch (t) {
    case ScalarType::kInt8: return load_as<int8_t>(p, be);
    case ScalarType::kUInt8: return load_as<uint8_t>(p, be);
    case ScalarType::kInt16: return load_as<int16_t>(p, be);
    case ScalarType::kUInt16: return load_as<uint16_t>(p, be);
    case ScalarType::kInt32: return load_as<int32_t>(p, be);
    case ScalarType::kUInt32: return load_as<uint32_t>(p, be);
    case ScalarType::kInt64: return static_cast<double>(load_as<int64_t>(p, be));
    case ScalarType::kUInt64: return static_cast<double>(load_as<uint64_t>(p, be));
    case ScalarType::kFloat32: return static_cast<double>(load_as<float>(p, be));
    case ScalarType::kFloat64: return load_as<double>(p, be);
  }
  return 0;
}

namespace {

template <class T>
bool in_range(double v) {
  return v == std::floor(v) && v >= static_cast<double>(std::numeric_limits<T>::min()) &&
         v < std::ldexp(1.0, std::numeric_limits<T>::digits);
}

}  // namespace

bool representable(double v, ScalarType t) {
  switch (t) {
    case ScalarType::kInt8: return in_range<int8_t>(v);
    case ScalarType::kUInt8: return in_range<uint8_t>(v);
    case ScalarType::kInt16: return in_range<int16_t>(v);
    case ScalarType::kUInt16: return in_range<uint16_t>(v);
    case ScalarType::kInt32: return in_range<int32_t>(v);
    case ScalarType::kUInt32: return in_range<uint32_t>(v);
    case ScalarType::kInt64: return in_range<int64_t>(v);
    case ScalarType::kUInt64: return in_range<uint64_t>(v);
    case ScalarType::kFloat32:
    case ScalarType::kFloat64: return true;
  }
  return false;
}

bool store_scalar(double v, ScalarType t, std::string& out) {
  switch (t) {
    case ScalarType::kInt8: return store_int<int8_t>(v, out);
    case ScalarType::kUInt8: return store_int<uint8_t>(v, out);
    case ScalarType::kInt16: return store_int<int16_t>(v, out);
    case ScalarType::kUInt16: return store_int<uint16_t>(v, out);
    case ScalarType::kInt32: return store_int<int32_t>(v, out);
    case ScalarType::kUInt32: return store_int<uint32_t>(v, out);
    case ScalarType::kInt64: return store_int<int64_t>(v, out);
    case ScalarType::kUInt64: return store_int<uint64_t>(v, out);
    case ScalarType::kFloat32:
      store_as<float>(static_cast<float>(v), out);
      return true;
    case ScalarType::kFloat64:
      store_as<double>(v, out);
      return true;
  }
  return false;
}

void append_text(double v, ScalarType t, std::string& out) {
  char buf[64];
  std::to_chars_result r{};
  if (t == ScalarType::kFloat32) {
    r = std::to_chars(buf, buf + sizeof(buf), static_cast<float>(v));
  } else if (t == ScalarType::kFloat64) {
    r = std::to_chars(buf, buf + sizeof(buf), v);
  } else if (t == ScalarType::kUInt64) {
    r = std::to_chars(buf, buf + sizeof(buf), static_cast<uint64_t>(v));
  } else {
    r = std::to_chars(buf, buf + sizeof(buf), static_cast<int64_t>(v));
  }
  out.append(buf, r.ptr);
}

std::string quote(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '\'';
  out.append(text);
  out += '\'';
  return out;
}

Error unrepresentable(const PointField& f, size_t row) {
  std::ostringstream os;
  os << "field '" << f.name << "' row " << row << ": value " << f.values[row] << " is not representable as "
     << to_string(f.type);
  return make_error(ErrorCode::kInvalidArgument, os.str());
}

}  // namespace point_file

using point_file::quote;

Result<PointTable> read_point_table(const std::string& path) {
  std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".pcd") return read_pcd(path);
  if (ext == ".ply") return read_ply(path);
  return make_error(ErrorCode::kUnsupported, path + ": not a .pcd or .ply file name");
}

Status write_point_table(const std::string& path, const PointTable& table) {
  std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".pcd") return write_pcd(path, table);
  if (ext == ".ply") return write_ply(path, table);
  return make_error(ErrorCode::kUnsupported, path + ": not a .pcd or .ply file name");
}

Result<PointCloud> to_point_cloud(const PointTable& table, const std::string& source) {
  const PointField* x = table.find("x");
  const PointField* y = table.find("y");
  const PointField* z = table.find("z");
  if (!x || !y || !z) return make_error(ErrorCode::kNotFound, source + ": needs fields x, y and z");
  const PointField* intensity = nullptr;
  for (const char* name : {"intensity", "scalar_intensity", "reflectance", "i"}) {
    if (!intensity) intensity = table.find(name);
  }
  const PointField* ring = table.find("ring");
  PointCloud cloud;
  cloud.points.resize(table.size());
  for (size_t i = 0; i < table.size(); ++i) {
    Point& p = cloud.points[i];
    p.x = static_cast<float>(x->values[i]);
    p.y = static_cast<float>(y->values[i]);
    p.z = static_cast<float>(z->values[i]);
    if (intensity) p.intensity = static_cast<float>(intensity->values[i]);
    if (ring) {
      const double r = ring->values[i];
      if (!(r >= 0 && r <= Point::kNoRing && r == std::floor(r))) {
        return make_error(ErrorCode::kCorrupt, source + ": point " + std::to_string(i) + " has ring " +
                                                   std::to_string(r) + ", not an integer in [0, 65535]");
      }
      p.ring = static_cast<uint16_t>(r);
    }
  }
  return cloud;
}

Result<PointCloud> read_point_cloud(const std::string& path) {
  SLICT_ASSIGN_OR_RETURN(PointTable table, read_point_table(path));
  return to_point_cloud(table, path);
}

PointTable to_point_table(const PointCloud& cloud) {
  PointTable t;
  const size_t n = cloud.size();
  bool has_ring = false;
  for (const char* name : {"x", "y", "z", "intensity"}) t.fields.push_back({name, ScalarType::kFloat32, std::vector<double>(n)});
  for (size_t i = 0; i < n; ++i) {
    const Point& p = cloud.points[i];
    t.fields[0].values[i] = static_cast<double>(p.x);
    t.fields[1].values[i] = static_cast<double>(p.y);
    t.fields[2].values[i] = static_cast<double>(p.z);
    t.fields[3].values[i] = static_cast<double>(p.intensity);
    has_ring = has_ring || p.ring != Point::kNoRing;
  }
  if (has_ring) {
    PointField& r = t.add("ring", ScalarType::kUInt16);
    for (size_t i = 0; i < n; ++i) r.values[i] = cloud.points[i].ring;  // 65535 = Point::kNoRing
  }
  return t;
}

}  // namespace slict::mapping
