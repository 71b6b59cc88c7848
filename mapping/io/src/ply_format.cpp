// PLY (paulbourke.net/dataformats/ply): header of elements and properties, then the elements in order,
// as ascii (one element per line) or binary (little- or big-endian). The vertex element's scalar
// properties become the table; list properties and the other elements are skipped.
#include <cmath>
#include <string>

#include "pcd_ply_detail.hpp"

namespace slict::mapping {

namespace {

using point_file::quote;
using point_file::split_words;

struct PlyProperty {
  std::string name;
  bool is_list = false;
  ScalarType type = ScalarType::kFloat32;  // the item type for lists
  ScalarType count_type = ScalarType::kUInt8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { kAscii, kLittle, kBig };

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  size_t data_offset = 0;
  size_t lines = 0;
};

bool ply_type(std::string_view name, ScalarType& t) {
  struct Name {
    const char* a;
    const char* b;
    ScalarType t;
  };
  static constexpr Name kNames[] = {{"char", "int8", ScalarType::kInt8},       {"uchar", "uint8", ScalarType::kUInt8},
                                    {"short", "int16", ScalarType::kInt16},    {"ushort", "uint16", ScalarType::kUInt16},
                                    {"int", "int32", ScalarType::kInt32},      {"uint", "uint32", ScalarType::kUInt32},
                                    {"float", "float32", ScalarType::kFloat32}, {"double", "float64", ScalarType::kFloat64}};
  for (const Name& n : kNames) {
    if (name == n.a || name == n.b) {
      t = n.t;
      return true;
    }
  }
  return false;
}

Error header_error(const std::string& source, size_t line, const std::string& what) {
  return make_error(ErrorCode::kCorrupt, source + ": header line " + std::to_string(line) + ": " + what);
}

Result<PlyHeader> parse_header(std::string_view bytes, const std::string& source) {
  PlyHeader h;
  size_t pos = 0, line_no = 0;
  bool have_format = false;
  while (pos < bytes.size()) {
    const size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) break;
    const std::string_view line = bytes.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    const auto w = split_words(line);
    if (line_no == 1) {
      if (w.size() != 1 || w[0] != "ply") return header_error(source, 1, "not a PLY file (no 'ply' magic line)");
      continue;
    }
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() != 3 || w[2] != "1.0") return header_error(source, line_no, "format needs '<encoding> 1.0'");
      if (w[1] == "ascii") {
        h.format = PlyFormat::kAscii;
      } else if (w[1] == "binary_little_endian") {
        h.format = PlyFormat::kLittle;
      } else if (w[1] == "binary_big_endian") {
        h.format = PlyFormat::kBig;
      } else {
        return header_error(source, line_no, "unknown format " + quote(w[1]));
      }
      have_format = true;
    } else if (w[0] == "element") {
      uint64_t n = 0;
      if (w.size() != 3 || !point_file::parse_count(w[2], n)) return header_error(source, line_no, "element needs a name and a count");
      h.elements.push_back({std::string(w[1]), n, {}});
    } else if (w[0] == "property") {
      if (h.elements.empty()) return header_error(source, line_no, "property before any element");
      PlyProperty p;
      if (w.size() == 5 && w[1] == "list") {
        p.is_list = true;
        if (!ply_type(w[2], p.count_type) || !ply_type(w[3], p.type) || p.count_type == ScalarType::kFloat32 ||
            p.count_type == ScalarType::kFloat64) {
          return header_error(source, line_no, "list property " + quote(w[4]) + " has an unknown or non-integer type");
        }
        p.name = std::string(w[4]);
      } else if (w.size() == 3) {
        if (!ply_type(w[1], p.type)) return header_error(source, line_no, "unknown property type " + quote(w[1]));
        p.name = std::string(w[2]);
      } else {
        return header_error(source, line_no, "property needs '<type> <name>' or 'list <count type> <type> <name>'");
      }
      h.elements.back().properties.push_back(p);
    } else if (w[0] == "end_header") {
      if (!have_format) return header_error(source, line_no, "end_header before format");
      h.data_offset = pos;
      h.lines = line_no;
      return h;
    } else {
      return header_error(source, line_no, "unknown keyword " + quote(w[0]));
    }
  }
  return make_error(ErrorCode::kTruncated, source + ": the PLY header has no end_header line");
}

/// Reads elements in order; the vertex element's scalar properties go to `table`.
class BodyReader {
 public:
  BodyReader(std::string_view bytes, const PlyHeader& h, const std::string& source)
      : bytes_(bytes), h_(h), source_(source), pos_(h.data_offset), line_(h.lines) {}

  Status read(PointTable& table) {
    for (const PlyElement& e : h_.elements) {
      const bool vertex = e.name == "vertex";
      std::vector<int> column(e.properties.size(), -1);
      if (vertex) {
        for (size_t p = 0; p < e.properties.size(); ++p) {
          if (e.properties[p].is_list) continue;
          column[p] = static_cast<int>(table.fields.size());
          table.fields.push_back({e.properties[p].name, e.properties[p].type, {}});
        }
        if (Status s = table.check(); !s) return make_error(ErrorCode::kCorrupt, source_ + ": " + s.error().message);
      }
      if (e.properties.empty()) {  // holds no data, whatever its count
        if (vertex) return ok_status();
        continue;
      }
      for (uint64_t i = 0; i < e.count; ++i) {
        SLICT_RETURN_IF_ERROR(h_.format == PlyFormat::kAscii ? ascii_element(e, i, column, table)
                                                             : binary_element(e, i, column, table));
      }
      if (vertex) return ok_status();  // nothing after the vertices is needed
    }
    return make_error(ErrorCode::kNotFound, source_ + ": no 'vertex' element");
  }

 private:
  Error truncated(const PlyElement& e, uint64_t i) const {
    return make_error(ErrorCode::kTruncated, source_ + ": data ends at byte " + std::to_string(pos_) + " inside " + e.name +
                                                 " " + std::to_string(i) + " of " + std::to_string(e.count));
  }

  Status binary_element(const PlyElement& e, uint64_t i, const std::vector<int>& column, PointTable& t) {
    const bool big = h_.format == PlyFormat::kBig;
    const auto* base = reinterpret_cast<const unsigned char*>(bytes_.data());
    for (size_t p = 0; p < e.properties.size(); ++p) {
      const PlyProperty& prop = e.properties[p];
      if (prop.is_list) {
        const size_t cs = scalar_size(prop.count_type);
        if (bytes_.size() - pos_ < cs) return truncated(e, i);
        const double n = point_file::load_scalar(base + pos_, prop.count_type, big);
        pos_ += cs;
        if (n < 0) return make_error(ErrorCode::kCorrupt, source_ + ": negative list length at byte " + std::to_string(pos_ - cs));
        const uint64_t skip = static_cast<uint64_t>(n) * scalar_size(prop.type);
        if (bytes_.size() - pos_ < skip) return truncated(e, i);
        pos_ += skip;
        continue;
      }
      const size_t s = scalar_size(prop.type);
      if (bytes_.size() - pos_ < s) return truncated(e, i);
      if (column[p] >= 0) t.fields[static_cast<size_t>(column[p])].values.push_back(point_file::load_scalar(base + pos_, prop.type, big));
      pos_ += s;
    }
    return ok_status();
  }

  Status ascii_element(const PlyElement& e, uint64_t i, const std::vector<int>& column, PointTable& t) {
    std::vector<std::string_view> w;
    while (w.empty()) {
      if (pos_ >= bytes_.size()) return truncated(e, i);
      const size_t eol = bytes_.find('\n', pos_);
      const std::string_view line = bytes_.substr(pos_, (eol == std::string_view::npos ? bytes_.size() : eol) - pos_);
      pos_ = eol == std::string_view::npos ? bytes_.size() : eol + 1;
      ++line_;
      w = split_words(line);
    }
    size_t k = 0;
    const auto bad = [&](const std::string& what) {
      return make_error(ErrorCode::kCorrupt, source_ + ": line " + std::to_string(line_) + ": " + what);
    };
    for (size_t p = 0; p < e.properties.size(); ++p) {
      const PlyProperty& prop = e.properties[p];
      double v = 0;
      if (k >= w.size()) return bad(e.name + " " + std::to_string(i) + " has too few values");
      if (!point_file::parse_number(w[k++], v)) return bad(quote(w[k - 1]) + " is not a number");
      if (prop.is_list) {
        // The bound first: a count beyond it (6.9e59, say) is no integer type's value to convert.
        if (!(v >= 0 && v <= static_cast<double>(w.size() - k)) || v != std::floor(v)) {
          return bad("list length " + quote(w[k - 1]) + " does not fit the line");
        }
        k += static_cast<size_t>(v);
        continue;
      }
      if (!point_file::representable(v, prop.type)) return bad(quote(w[k - 1]) + " is not a " + to_string(prop.type) + " value");
      if (prop.type == ScalarType::kFloat32) v = static_cast<double>(static_cast<float>(v));  // as binary would hold it
      if (column[p] >= 0) t.fields[static_cast<size_t>(column[p])].values.push_back(v);
    }
    if (k != w.size()) return bad(e.name + " " + std::to_string(i) + " has " + std::to_string(w.size()) + " values, expected " + std::to_string(k));
    return ok_status();
  }

  std::string_view bytes_;
  const PlyHeader& h_;
  const std::string& source_;
  size_t pos_;
  size_t line_;
};

}  // namespace

Result<PointTable> parse_ply(std::string_view bytes, const std::string& source) {
  SLICT_ASSIGN_OR_RETURN(const PlyHeader h, parse_header(bytes, source));
  PointTable t;
  BodyReader reader(bytes, h, source);
  SLICT_RETURN_IF_ERROR(reader.read(t));
  return t;
}

Result<PointTable> read_ply(const std::string& path) {
  SLICT_ASSIGN_OR_RETURN(const std::string bytes, point_file::read_file(path));
  return parse_ply(bytes, path);
}

namespace {

Result<const char*> ply_type_name(const PointField& f) {
  switch (f.type) {
    case ScalarType::kInt8: return "char";
    case ScalarType::kUInt8: return "uchar";
    case ScalarType::kInt16: return "short";
    case ScalarType::kUInt16: return "ushort";
    case ScalarType::kInt32: return "int";
    case ScalarType::kUInt32: return "uint";
    case ScalarType::kFloat32: return "float";
    case ScalarType::kFloat64: return "double";
    case ScalarType::kInt64:
    case ScalarType::kUInt64: break;
  }
  return make_error(ErrorCode::kUnsupported, "field " + quote(f.name) + ": PLY has no 64-bit integer type");
}

}  // namespace

Result<std::string> encode_ply(const PointTable& table, PlyEncoding encoding) {
  SLICT_RETURN_IF_ERROR(table.check());
  const size_t n = table.size();
  std::string out = "ply\nformat ";
  out += encoding == PlyEncoding::kAscii ? "ascii" : "binary_little_endian";
  out += " 1.0\ncomment written by slict\nelement vertex " + std::to_string(n) + "\n";
  for (const auto& f : table.fields) {
    SLICT_ASSIGN_OR_RETURN(const char* type, ply_type_name(f));
    out += std::string("property ") + type + " " + f.name + "\n";
  }
  out += "end_header\n";
  for (size_t i = 0; i < n; ++i) {
    for (size_t c = 0; c < table.fields.size(); ++c) {
      const PointField& f = table.fields[c];
      if (encoding == PlyEncoding::kAscii) {
        if (c) out += ' ';
        if (!point_file::representable(f.values[i], f.type)) return point_file::unrepresentable(f, i);
        point_file::append_text(f.values[i], f.type, out);
      } else if (!point_file::store_scalar(f.values[i], f.type, out)) {
        return point_file::unrepresentable(f, i);
      }
    }
    if (encoding == PlyEncoding::kAscii) out += '\n';
  }
  return out;
}

Status write_ply(const std::string& path, const PointTable& table, PlyEncoding encoding) {
  auto bytes = encode_ply(table, encoding);
  if (!bytes) return bytes.error().wrap(path);
  return point_file::write_file(path, *bytes);
}

}  // namespace slict::mapping
