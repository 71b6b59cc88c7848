// Record headers of the ROS 1 bag v2.0 format: parsing and building fields, records in memory.
#include "rosbag1_format.hpp"

#include <limits>

#include "rosbag1_bytes.hpp"

namespace slict::io::ros1_detail {

Result<HeaderFields> HeaderFields::parse(std::span<const uint8_t> bytes) {
  HeaderFields out;
  ByteCursor cursor(bytes);
  while (!cursor.at_end()) {
    const size_t at = cursor.pos();
    uint32_t field_len = 0;
    std::span<const uint8_t> field;
    if (!cursor.read(field_len) || !cursor.read_bytes(field_len, field)) {
      return make_error(ErrorCode::kCorrupt, "header field at offset " + std::to_string(at) + " runs past the " +
                                                 std::to_string(bytes.size()) + "-byte header");
    }
    size_t eq = 0;
    while (eq < field.size() && field[eq] != '=') ++eq;
    if (eq == field.size()) {
      return make_error(ErrorCode::kCorrupt, "header field at offset " + std::to_string(at) + " has no '='");
    }
    out.fields_.emplace_back(std::string(field.begin(), field.begin() + static_cast<std::ptrdiff_t>(eq)),
                             std::string(field.begin() + static_cast<std::ptrdiff_t>(eq) + 1, field.end()));
  }
  return out;
}

const std::string* HeaderFields::find(std::string_view name) const {
  for (auto it = fields_.rbegin(); it != fields_.rend(); ++it) {
    if (it->first == name) return &it->second;
  }
  return nullptr;
}

Result<std::string> HeaderFields::string(std::string_view name) const {
  const std::string* value = find(name);
  if (value == nullptr) return make_error(ErrorCode::kCorrupt, "header has no field '" + std::string(name) + "'");
  return *value;
}

template <class T>
Result<T> HeaderFields::fixed(std::string_view name) const {
  const std::string* value = find(name);
  if (value == nullptr) return make_error(ErrorCode::kCorrupt, "header has no field '" + std::string(name) + "'");
  if (value->size() != sizeof(T)) {
    return make_error(ErrorCode::kCorrupt, "header field '" + std::string(name) + "' has " +
                                               std::to_string(value->size()) + " bytes, expected " +
                                               std::to_string(sizeof(T)));
  }
  return load_le<T>(reinterpret_cast<const uint8_t*>(value->data()));
}

Result<uint8_t> HeaderFields::u8(std::string_view name) const { return fixed<uint8_t>(name); }
Result<uint32_t> HeaderFields::u32(std::string_view name) const { return fixed<uint32_t>(name); }
Result<uint64_t> HeaderFields::u64(std::string_view name) const { return fixed<uint64_t>(name); }

Result<Time> HeaderFields::time(std::string_view name) const {
  SLICT_ASSIGN_OR_RETURN(const uint64_t packed, fixed<uint64_t>(name));
  const auto sec = static_cast<uint32_t>(packed & 0xffffffffu);
  const auto nsec = static_cast<uint32_t>(packed >> 32);
  return Time::from_sec_nsec(sec, nsec);
}

HeaderBuilder& HeaderBuilder::add(std::string_view name, std::string_view value) {
  ByteSink sink(bytes_);
  sink.put(static_cast<uint32_t>(name.size() + 1 + value.size()));
  bytes_.insert(bytes_.end(), name.begin(), name.end());
  bytes_.push_back('=');
  bytes_.insert(bytes_.end(), value.begin(), value.end());
  return *this;
}

namespace {
template <class T>
std::string_view as_bytes(const T& v) {
  return std::string_view(reinterpret_cast<const char*>(&v), sizeof(T));
}
}  // namespace

HeaderBuilder& HeaderBuilder::add_u8(std::string_view name, uint8_t v) { return add(name, as_bytes(v)); }
HeaderBuilder& HeaderBuilder::add_u32(std::string_view name, uint32_t v) { return add(name, as_bytes(v)); }
HeaderBuilder& HeaderBuilder::add_u64(std::string_view name, uint64_t v) { return add(name, as_bytes(v)); }

HeaderBuilder& HeaderBuilder::add_time(std::string_view name, Time t) {
  const uint64_t packed = static_cast<uint64_t>(static_cast<uint32_t>(t.sec_part())) |
                          (static_cast<uint64_t>(static_cast<uint32_t>(t.nsec_part())) << 32);
  return add_u64(name, packed);
}

Result<RecordView> parse_record(std::span<const uint8_t> buffer, size_t pos) {
  ByteCursor cursor(buffer.subspan(pos));
  uint32_t header_len = 0;
  uint32_t data_len = 0;
  std::span<const uint8_t> header;
  RecordView record;
  if (!cursor.read(header_len) || !cursor.read_bytes(header_len, header)) {
    return make_error(ErrorCode::kTruncated, "record at offset " + std::to_string(pos) + ": header of " +
                                                 std::to_string(header_len) + " bytes runs past the end (" +
                                                 std::to_string(buffer.size()) + " bytes)");
  }
  if (!cursor.read(data_len) || !cursor.read_bytes(data_len, record.data)) {
    return make_error(ErrorCode::kTruncated, "record at offset " + std::to_string(pos) + ": data of " +
                                                 std::to_string(data_len) + " bytes runs past the end (" +
                                                 std::to_string(buffer.size()) + " bytes)");
  }
  auto fields = HeaderFields::parse(header);
  if (!fields.ok()) return fields.error().wrap("record at offset " + std::to_string(pos));
  record.header = std::move(fields).value();
  record.end = pos + cursor.pos();
  return record;
}

void append_record(std::vector<uint8_t>& out, const std::vector<uint8_t>& header, std::span<const uint8_t> data) {
  ByteSink sink(out);
  sink.put(static_cast<uint32_t>(header.size()));
  sink.put_bytes(header);
  sink.put(static_cast<uint32_t>(data.size()));
  sink.put_bytes(data);
}

bool fits_ros1_time(Time t) {
  return t.ns() >= 0 && t.sec_part() <= static_cast<int64_t>(std::numeric_limits<uint32_t>::max());
}

const char* compression_name(Compression compression) {
  switch (compression) {
    case Compression::kNone: return "none";
    case Compression::kBz2: return "bz2";
    case Compression::kLz4: return "lz4";
    case Compression::kZstd: return "zstd";
  }
  return "unknown";
}

Result<Compression> parse_compression(const std::string& name) {
  if (name == "none") return Compression::kNone;
  if (name == "bz2") return Compression::kBz2;
  if (name == "lz4") return Compression::kLz4;
  return make_error(ErrorCode::kUnsupported, "chunk compression '" + name + "' (ROS 1 bags use none, bz2 or lz4)");
}

}  // namespace slict::io::ros1_detail
