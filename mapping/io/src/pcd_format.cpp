// PCD v0.7 (pointclouds.org/documentation/tutorials/pcd_file_format.html): header, then DATA ascii
// (one point per line), binary (packed points, little-endian) or binary_compressed (uint32 compressed
// and uncompressed sizes, then LZF of the fields laid out one after another).
#include <cstring>
#include <string>

#include "pcd_ply_detail.hpp"

namespace slict::mapping {

namespace {

using point_file::quote;
using point_file::split_words;

struct PcdField {
  std::string name;
  char type = 'F';
  uint64_t size = 4;
  uint64_t count = 1;
  ScalarType scalar = ScalarType::kFloat32;
};

struct PcdHeader {
  std::vector<PcdField> fields;
  uint64_t width = 0, height = 1, points = 0;
  bool has_points = false;
  std::string data;
  size_t data_offset = 0;  // first byte after the DATA line
  size_t data_line = 0;
};

Error header_error(const std::string& source, size_t line, const std::string& what) {
  return make_error(ErrorCode::kCorrupt, source + ": header line " + std::to_string(line) + ": " + what);
}

Result<ScalarType> pcd_scalar(char type, uint64_t size) {
  if (type == 'F' && size == 4) return ScalarType::kFloat32;
  if (type == 'F' && size == 8) return ScalarType::kFloat64;
  if (type == 'I' && size == 1) return ScalarType::kInt8;
  if (type == 'I' && size == 2) return ScalarType::kInt16;
  if (type == 'I' && size == 4) return ScalarType::kInt32;
  if (type == 'I' && size == 8) return ScalarType::kInt64;
  if (type == 'U' && size == 1) return ScalarType::kUInt8;
  if (type == 'U' && size == 2) return ScalarType::kUInt16;
  if (type == 'U' && size == 4) return ScalarType::kUInt32;
  if (type == 'U' && size == 8) return ScalarType::kUInt64;
  return make_error(ErrorCode::kUnsupported, std::string("TYPE ") + type + " with SIZE " + std::to_string(size));
}

/// Values (columns) one point may hold, all fields' COUNTs together: each becomes a column, so this
/// bounds the memory a header alone can ask for (descriptors such as FPFH 33, VFH 308 or SHOT 352 fit).
constexpr uint64_t kMaxValuesPerPoint = 4096;

/// Reads the header up to and including the DATA line.
Result<PcdHeader> parse_header(std::string_view bytes, const std::string& source) {
  PcdHeader h;
  size_t pos = 0, line_no = 0;
  bool have_fields = false, have_size = false, have_type = false, have_count = false;
  while (pos < bytes.size()) {
    const size_t eol = bytes.find('\n', pos);
    const std::string_view line = bytes.substr(pos, (eol == std::string_view::npos ? bytes.size() : eol) - pos);
    pos = eol == std::string_view::npos ? bytes.size() : eol + 1;
    ++line_no;
    const auto w = split_words(line);
    if (w.empty() || w[0].front() == '#') continue;
    const std::string key(w[0]);
    const size_t nvalues = w.size() - 1;
    const auto per_field = [&](const char* what) -> Status {
      if (!have_fields) return header_error(source, line_no, std::string(what) + " before FIELDS");
      if (nvalues != h.fields.size()) {
        return header_error(source, line_no, std::string(what) + " has " + std::to_string(nvalues) +
                                                 " entries but FIELDS has " + std::to_string(h.fields.size()));
      }
      return ok_status();
    };
    if (key == "VERSION") {
      continue;
    } else if (key == "FIELDS" || key == "COLUMNS") {
      if (nvalues == 0) return header_error(source, line_no, "FIELDS lists no field");
      for (size_t i = 1; i < w.size(); ++i) h.fields.push_back({std::string(w[i]), 'F', 4, 1, ScalarType::kFloat32});
      have_fields = true;
    } else if (key == "SIZE") {
      SLICT_RETURN_IF_ERROR(per_field("SIZE"));
      for (size_t i = 0; i < nvalues; ++i) {
        if (!point_file::parse_count(w[i + 1], h.fields[i].size)) {
          return header_error(source, line_no, "SIZE entry " + quote(w[i + 1]) + " is not a number");
        }
      }
      have_size = true;
    } else if (key == "TYPE") {
      SLICT_RETURN_IF_ERROR(per_field("TYPE"));
      for (size_t i = 0; i < nvalues; ++i) {
        if (w[i + 1].size() != 1 || std::string_view("FIU").find(w[i + 1][0]) == std::string_view::npos) {
          return header_error(source, line_no, "TYPE entry " + quote(w[i + 1]) + " is not F, I or U");
        }
        h.fields[i].type = w[i + 1][0];
      }
      have_type = true;
    } else if (key == "COUNT") {
      SLICT_RETURN_IF_ERROR(per_field("COUNT"));
      for (size_t i = 0; i < nvalues; ++i) {
        if (!point_file::parse_count(w[i + 1], h.fields[i].count) || h.fields[i].count == 0 ||
            h.fields[i].count > 4096) {
          return header_error(source, line_no, "COUNT entry " + quote(w[i + 1]) + " is not in [1, 4096]");
        }
      }
      have_count = true;
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      uint64_t v = 0;
      if (nvalues != 1 || !point_file::parse_count(w[1], v)) return header_error(source, line_no, key + " needs one count");
      (key == "WIDTH" ? h.width : key == "HEIGHT" ? h.height : h.points) = v;
      if (key == "POINTS") h.has_points = true;
    } else if (key == "VIEWPOINT") {
      continue;
    } else if (key == "DATA") {
      if (nvalues != 1) return header_error(source, line_no, "DATA needs one of ascii, binary, binary_compressed");
      h.data = std::string(w[1]);
      h.data_offset = pos;
      h.data_line = line_no;
      if (!have_fields || !have_size || !have_type) {
        return header_error(source, line_no, "DATA before FIELDS, SIZE and TYPE are all given");
      }
      (void)have_count;
      uint64_t values = 0;
      for (PcdField& f : h.fields) {
        auto t = pcd_scalar(f.type, f.size);
        if (!t) return header_error(source, line_no, "field " + quote(f.name) + ": " + t.error().message);
        f.scalar = *t;
        values += f.count;
      }
      if (values > kMaxValuesPerPoint) {
        return make_error(ErrorCode::kUnsupported, source + ": header line " + std::to_string(line_no) + ": the fields hold " +
                                                       std::to_string(values) + " values per point, more than the " +
                                                       std::to_string(kMaxValuesPerPoint) + " this reader takes");
      }
      constexpr uint64_t kMaxPoints = uint64_t{1} << 40;
      if (h.width > kMaxPoints || h.height > kMaxPoints || (h.height != 0 && h.width > kMaxPoints / h.height)) {
        return header_error(source, line_no, "WIDTH x HEIGHT (" + std::to_string(h.width) + " x " +
                                                 std::to_string(h.height) + ") exceeds 2^40 points");
      }
      if (!h.has_points) h.points = h.width * h.height;
      if (h.points != h.width * h.height) {
        return header_error(source, line_no, "POINTS " + std::to_string(h.points) + " is not WIDTH x HEIGHT (" +
                                                 std::to_string(h.width) + " x " + std::to_string(h.height) + ")");
      }
      return h;
    } else {
      return header_error(source, line_no, "unknown header key " + quote(key));
    }
  }
  return make_error(ErrorCode::kTruncated, source + ": the PCD header has no DATA line");
}

/// Output columns: one per field element; padding fields named "_" are dropped.
struct Layout {
  struct Column {
    size_t field;
    size_t element;
    size_t byte;  // offset within a packed point
    int out = -1; // output column, -1 for padding
  };
  std::vector<Column> columns;
  size_t point_bytes = 0;
};

Layout make_layout(const PcdHeader& h, PointTable& table) {
  Layout l;
  for (size_t f = 0; f < h.fields.size(); ++f) {
    const PcdField& pf = h.fields[f];
    for (size_t e = 0; e < pf.count; ++e) {
      Layout::Column c{f, e, l.point_bytes, -1};
      if (pf.name != "_") {
        c.out = static_cast<int>(table.fields.size());
        table.fields.push_back({pf.count == 1 ? pf.name : pf.name + "_" + std::to_string(e), pf.scalar, {}});
      }
      l.columns.push_back(c);
      l.point_bytes += pf.size;
    }
  }
  return l;
}

Status parse_ascii(std::string_view bytes, const PcdHeader& h, const Layout& l, PointTable& t,
                   const std::string& source) {
  size_t pos = h.data_offset, line_no = h.data_line;
  size_t point = 0;
  while (point < h.points) {
    if (pos >= bytes.size()) {
      return make_error(ErrorCode::kTruncated, source + ": ascii data ends after " + std::to_string(point) + " of " +
                                                   std::to_string(h.points) + " points");
    }
    const size_t eol = bytes.find('\n', pos);
    const std::string_view line = bytes.substr(pos, (eol == std::string_view::npos ? bytes.size() : eol) - pos);
    pos = eol == std::string_view::npos ? bytes.size() : eol + 1;
    ++line_no;
    const auto w = split_words(line);
    if (w.empty()) continue;
    if (w.size() != l.columns.size()) {
      return make_error(ErrorCode::kCorrupt, source + ": line " + std::to_string(line_no) + ": " +
                                                 std::to_string(w.size()) + " values, the header gives " +
                                                 std::to_string(l.columns.size()));
    }
    for (size_t c = 0; c < w.size(); ++c) {
      double v = 0;
      if (!point_file::parse_number(w[c], v)) {
        return make_error(ErrorCode::kCorrupt, source + ": line " + std::to_string(line_no) + ": " + quote(w[c]) +
                                                   " is not a number");
      }
      const ScalarType type = h.fields[l.columns[c].field].scalar;
      if (!point_file::representable(v, type)) {
        return make_error(ErrorCode::kCorrupt, source + ": line " + std::to_string(line_no) + ": " + quote(w[c]) +
                                                   " is not a " + to_string(type) + " value");
      }
      if (type == ScalarType::kFloat32) v = static_cast<double>(static_cast<float>(v));  // what binary would hold
      if (l.columns[c].out >= 0) t.fields[static_cast<size_t>(l.columns[c].out)].values.push_back(v);
    }
    ++point;
  }
  return ok_status();
}

Status parse_binary(std::string_view bytes, const PcdHeader& h, const Layout& l, PointTable& t,
                    const std::string& source) {
  const uint64_t need = h.points * l.point_bytes;
  const uint64_t have = bytes.size() - h.data_offset;
  if (l.point_bytes == 0 || need / l.point_bytes != h.points || have < need) {
    return make_error(ErrorCode::kTruncated, source + ": binary data from byte " + std::to_string(h.data_offset) +
                                                 " has " + std::to_string(have) + " bytes; " + std::to_string(h.points) +
                                                 " points of " + std::to_string(l.point_bytes) + " bytes need " +
                                                 std::to_string(need));
  }
  const auto* base = reinterpret_cast<const unsigned char*>(bytes.data()) + h.data_offset;
  for (auto& f : t.fields) f.values.resize(h.points);
  for (const auto& c : l.columns) {
    if (c.out < 0) continue;
    auto& values = t.fields[static_cast<size_t>(c.out)].values;
    const ScalarType type = h.fields[c.field].scalar;
    for (uint64_t i = 0; i < h.points; ++i) values[i] = point_file::load_scalar(base + i * l.point_bytes + c.byte, type, false);
  }
  return ok_status();
}

/// LZF decompression (the format of liblzf, which PCL uses). False on malformed input.
bool lzf_decompress(const unsigned char* in, size_t in_len, unsigned char* out, size_t out_len) {
  size_t ip = 0, op = 0;
  while (ip < in_len) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const size_t len = ctrl + 1;
      if (ip + len > in_len || op + len > out_len) return false;
      std::memcpy(out + op, in + ip, len);
      ip += len;
      op += len;
    } else {
      size_t len = ctrl >> 5;
      size_t back = (static_cast<size_t>(ctrl & 0x1f) << 8) + 1;
      if (len == 7) {
        if (ip >= in_len) return false;
        len += in[ip++];
      }
      if (ip >= in_len) return false;
      back += in[ip++];
      len += 2;
      if (back > op || op + len > out_len) return false;
      for (size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];
    }
  }
  return op == out_len;
}

Status parse_compressed(std::string_view bytes, const PcdHeader& h, const Layout& l, PointTable& t,
                        const std::string& source) {
  const size_t at = h.data_offset;
  if (bytes.size() < at + 8) return make_error(ErrorCode::kTruncated, source + ": binary_compressed data has no size words");
  uint32_t packed = 0, unpacked = 0;
  std::memcpy(&packed, bytes.data() + at, 4);
  std::memcpy(&unpacked, bytes.data() + at + 4, 4);
  const uint64_t need = h.points * l.point_bytes;  // no overflow: <= 2^40 points of <= 4096 8-byte values
  if (unpacked != need) {
    return make_error(ErrorCode::kCorrupt, source + ": binary_compressed holds " + std::to_string(unpacked) +
                                               " bytes uncompressed; " + std::to_string(h.points) + " points need " +
                                               std::to_string(need));
  }
  if (uint64_t{unpacked} > uint64_t{packed} * 100 + 64) {  // LZF expands at most ~88 times
    return make_error(ErrorCode::kCorrupt, source + ": binary_compressed claims " + std::to_string(unpacked) +
                                               " bytes from " + std::to_string(packed) + ", more than LZF can encode");
  }
  if (bytes.size() - at - 8 < packed) {
    return make_error(ErrorCode::kTruncated, source + ": binary_compressed data at byte " + std::to_string(at + 8) +
                                                 " is shorter than its " + std::to_string(packed) + " bytes");
  }
  std::vector<unsigned char> raw(need);
  if (need > 0 && !lzf_decompress(reinterpret_cast<const unsigned char*>(bytes.data()) + at + 8, packed, raw.data(), need)) {
    return make_error(ErrorCode::kCorrupt, source + ": binary_compressed data at byte " + std::to_string(at + 8) +
                                               " is not valid LZF");
  }
  // Field-major: all points' values of field 0 (every element), then field 1, ...
  for (auto& f : t.fields) f.values.resize(h.points);
  size_t field_base = 0;
  size_t col = 0;
  for (size_t f = 0; f < h.fields.size(); ++f) {
    const PcdField& pf = h.fields[f];
    for (size_t e = 0; e < pf.count; ++e, ++col) {
      const auto& c = l.columns[col];
      if (c.out < 0) continue;
      auto& values = t.fields[static_cast<size_t>(c.out)].values;
      for (uint64_t i = 0; i < h.points; ++i) {
        values[i] = point_file::load_scalar(raw.data() + field_base + (i * pf.count + e) * pf.size, pf.scalar, false);
      }
    }
    field_base += h.points * pf.count * pf.size;
  }
  return ok_status();
}

}  // namespace

Result<PointTable> parse_pcd(std::string_view bytes, const std::string& source) {
  SLICT_ASSIGN_OR_RETURN(const PcdHeader h, parse_header(bytes, source));
  PointTable t;
  const Layout l = make_layout(h, t);
  if (Status s = t.check(); !s) return make_error(ErrorCode::kCorrupt, source + ": " + s.error().message);
  if (h.data == "ascii") {
    SLICT_RETURN_IF_ERROR(parse_ascii(bytes, h, l, t, source));
  } else if (h.data == "binary") {
    SLICT_RETURN_IF_ERROR(parse_binary(bytes, h, l, t, source));
  } else if (h.data == "binary_compressed") {
    SLICT_RETURN_IF_ERROR(parse_compressed(bytes, h, l, t, source));
  } else {
    return make_error(ErrorCode::kUnsupported, source + ": header line " + std::to_string(h.data_line) + ": DATA " +
                                                   quote(h.data) + " is not ascii, binary or binary_compressed");
  }
  return t;
}

Result<PointTable> read_pcd(const std::string& path) {
  SLICT_ASSIGN_OR_RETURN(const std::string bytes, point_file::read_file(path));
  return parse_pcd(bytes, path);
}

namespace {

std::pair<char, size_t> pcd_type(ScalarType t) {
  switch (t) {
    case ScalarType::kInt8:
    case ScalarType::kInt16:
    case ScalarType::kInt32:
    case ScalarType::kInt64: return {'I', scalar_size(t)};
    case ScalarType::kUInt8:
    case ScalarType::kUInt16:
    case ScalarType::kUInt32:
    case ScalarType::kUInt64: return {'U', scalar_size(t)};
    case ScalarType::kFloat32:
    case ScalarType::kFloat64: return {'F', scalar_size(t)};
  }
  return {'F', 4};
}

}  // namespace

Result<std::string> encode_pcd(const PointTable& table, PcdEncoding encoding) {
  SLICT_RETURN_IF_ERROR(table.check());
  if (table.fields.empty()) return make_error(ErrorCode::kInvalidArgument, "a PCD file needs at least one field");
  for (const auto& f : table.fields) {
    if (f.name == "_") {
      return make_error(ErrorCode::kInvalidArgument, "field '_' is PCD's padding name, which readers drop: rename it");
    }
  }
  const size_t n = table.size();
  std::string out = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const auto& f : table.fields) (out += ' ') += f.name;
  out += "\nSIZE";
  for (const auto& f : table.fields) (out += ' ') += std::to_string(pcd_type(f.type).second);
  out += "\nTYPE";
  for (const auto& f : table.fields) (out += ' ') += pcd_type(f.type).first;
  out += "\nCOUNT";
  for (size_t i = 0; i < table.fields.size(); ++i) out += " 1";
  out += "\nWIDTH " + std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA ";
  out += encoding == PcdEncoding::kAscii ? "ascii\n" : "binary\n";
  for (size_t i = 0; i < n; ++i) {
    for (size_t c = 0; c < table.fields.size(); ++c) {
      const PointField& f = table.fields[c];
      if (encoding == PcdEncoding::kAscii) {
        if (c) out += ' ';
        if (!point_file::representable(f.values[i], f.type)) return point_file::unrepresentable(f, i);
        point_file::append_text(f.values[i], f.type, out);
      } else if (!point_file::store_scalar(f.values[i], f.type, out)) {
        return point_file::unrepresentable(f, i);
      }
    }
    if (encoding == PcdEncoding::kAscii) out += '\n';
  }
  return out;
}

Status write_pcd(const std::string& path, const PointTable& table, PcdEncoding encoding) {
  auto bytes = encode_pcd(table, encoding);
  if (!bytes) return bytes.error().wrap(path);
  return point_file::write_file(path, *bytes);
}

}  // namespace slict::mapping
