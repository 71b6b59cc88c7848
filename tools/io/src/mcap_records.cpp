// MCAP record parsing and building (see mcap_records.hpp for the layout).
#include "mcap_records.hpp"

#include <zlib.h>

#include <limits>

namespace slict::io::mcap {

uint32_t crc32(std::span<const uint8_t> bytes, uint32_t crc) {
  // zlib takes uInt lengths: feed large buffers in pieces.
  constexpr size_t kPiece = size_t{1} << 30;
  uLong value = crc;
  for (size_t at = 0; at < bytes.size(); at += kPiece) {
    const size_t n = std::min(kPiece, bytes.size() - at);
    value = ::crc32(value, bytes.data() + at, static_cast<uInt>(n));
  }
  return static_cast<uint32_t>(value);
}

Status Cursor::need(uint64_t n, const char* item) {
  if (bytes_.size() - pos_ < n) {
    return make_error(ErrorCode::kCorrupt, where_ + ": " + item + " of " + std::to_string(n) + " bytes at byte " +
                                               std::to_string(pos_) + " of its content runs past its end (" +
                                               std::to_string(bytes_.size()) + " bytes)");
  }
  return ok_status();
}

template <class T>
Status Cursor::read_le(T& v) {
  SLICT_RETURN_IF_ERROR(need(sizeof(T), "a field"));
  T out = 0;
  for (size_t i = 0; i < sizeof(T); ++i) out = static_cast<T>(out | (static_cast<T>(bytes_[pos_ + i]) << (8 * i)));
  pos_ += sizeof(T);
  v = out;
  return ok_status();
}

Status Cursor::u8(uint8_t& v) { return read_le(v); }
Status Cursor::u16(uint16_t& v) { return read_le(v); }
Status Cursor::u32(uint32_t& v) { return read_le(v); }
Status Cursor::u64(uint64_t& v) { return read_le(v); }

Status Cursor::bytes(std::span<const uint8_t>& v, bool wide) {
  uint64_t n = 0;
  if (wide) {
    SLICT_RETURN_IF_ERROR(u64(n));
  } else {
    uint32_t n32 = 0;
    SLICT_RETURN_IF_ERROR(u32(n32));
    n = n32;
  }
  SLICT_RETURN_IF_ERROR(need(n, "a byte array"));
  v = bytes_.subspan(pos_, static_cast<size_t>(n));
  pos_ += static_cast<size_t>(n);
  return ok_status();
}

Status Cursor::string(std::string& v) {
  std::span<const uint8_t> raw;
  SLICT_RETURN_IF_ERROR(bytes(raw));
  v.assign(reinterpret_cast<const char*>(raw.data()), raw.size());
  return ok_status();
}

Status Cursor::sub(Cursor& v) {
  std::span<const uint8_t> raw;
  SLICT_RETURN_IF_ERROR(bytes(raw));
  v = Cursor(raw, where_);
  return ok_status();
}

Result<RecordView> next_record(std::span<const uint8_t> buffer, size_t pos, uint64_t base, const std::string& where) {
  const size_t left = buffer.size() - pos;
  if (left < kRecordPrefix) {
    return make_error(ErrorCode::kTruncated, where + ": record at offset " + std::to_string(base + pos) + " needs " +
                                                 std::to_string(kRecordPrefix) + " bytes for opcode and length, " +
                                                 std::to_string(left) + " are left");
  }
  uint64_t length = 0;
  for (size_t i = 0; i < 8; ++i) length |= static_cast<uint64_t>(buffer[pos + 1 + i]) << (8 * i);
  if (length > left - kRecordPrefix) {
    return make_error(ErrorCode::kTruncated, where + ": record (opcode " + std::to_string(buffer[pos]) +
                                                 ") at offset " + std::to_string(base + pos) + " has length " +
                                                 std::to_string(length) + " but only " +
                                                 std::to_string(left - kRecordPrefix) + " bytes follow");
  }
  return RecordView{buffer[pos], pos, buffer.subspan(pos + kRecordPrefix, static_cast<size_t>(length))};
}

Result<Header> parse_header(std::span<const uint8_t> content, const std::string& where) {
  Cursor in(content, where + " (Header)");
  Header h;
  SLICT_RETURN_IF_ERROR(in.string(h.profile));
  SLICT_RETURN_IF_ERROR(in.string(h.library));
  return h;
}

Result<Footer> parse_footer(std::span<const uint8_t> content, const std::string& where) {
  Cursor in(content, where + " (Footer)");
  Footer f;
  SLICT_RETURN_IF_ERROR(in.u64(f.summary_start));
  SLICT_RETURN_IF_ERROR(in.u64(f.summary_offset_start));
  SLICT_RETURN_IF_ERROR(in.u32(f.summary_crc));
  return f;
}

Result<Schema> parse_schema(std::span<const uint8_t> content, const std::string& where) {
  Cursor in(content, where + " (Schema)");
  Schema s;
  std::span<const uint8_t> data;
  SLICT_RETURN_IF_ERROR(in.u16(s.id));
  SLICT_RETURN_IF_ERROR(in.string(s.name));
  SLICT_RETURN_IF_ERROR(in.string(s.encoding));
  SLICT_RETURN_IF_ERROR(in.bytes(data));
  s.data.assign(reinterpret_cast<const char*>(data.data()), data.size());
  return s;
}

Result<Channel> parse_channel(std::span<const uint8_t> content, const std::string& where) {
  Cursor in(content, where + " (Channel)");
  Channel c;
  SLICT_RETURN_IF_ERROR(in.u16(c.id));
  SLICT_RETURN_IF_ERROR(in.u16(c.schema_id));
  SLICT_RETURN_IF_ERROR(in.string(c.topic));
  SLICT_RETURN_IF_ERROR(in.string(c.message_encoding));
  Cursor map(std::span<const uint8_t>(), where);
  SLICT_RETURN_IF_ERROR(in.sub(map));
  while (!map.at_end()) {
    std::pair<std::string, std::string> kv;
    SLICT_RETURN_IF_ERROR(map.string(kv.first));
    SLICT_RETURN_IF_ERROR(map.string(kv.second));
    c.metadata.push_back(std::move(kv));
  }
  return c;
}

Result<MessageRecord> parse_message(std::span<const uint8_t> content, const std::string& where) {
  Cursor in(content, where + " (Message)");
  MessageRecord m;
  SLICT_RETURN_IF_ERROR(in.u16(m.channel_id));
  SLICT_RETURN_IF_ERROR(in.u32(m.sequence));
  SLICT_RETURN_IF_ERROR(in.u64(m.log_time));
  SLICT_RETURN_IF_ERROR(in.u64(m.publish_time));
  m.data = in.rest();
  return m;
}

Result<Chunk> parse_chunk(std::span<const uint8_t> content, const std::string& where) {
  Cursor in(content, where + " (Chunk)");
  Chunk c;
  SLICT_RETURN_IF_ERROR(in.u64(c.message_start_time));
  SLICT_RETURN_IF_ERROR(in.u64(c.message_end_time));
  SLICT_RETURN_IF_ERROR(in.u64(c.uncompressed_size));
  SLICT_RETURN_IF_ERROR(in.u32(c.uncompressed_crc));
  SLICT_RETURN_IF_ERROR(in.string(c.compression));
  SLICT_RETURN_IF_ERROR(in.bytes(c.records, /*wide=*/true));
  return c;
}

namespace {

Status parse_u16_u64_map(Cursor& in, std::vector<std::pair<uint16_t, uint64_t>>& out) {
  Cursor map(std::span<const uint8_t>(), "");
  SLICT_RETURN_IF_ERROR(in.sub(map));
  while (!map.at_end()) {
    std::pair<uint16_t, uint64_t> kv;
    SLICT_RETURN_IF_ERROR(map.u16(kv.first));
    SLICT_RETURN_IF_ERROR(map.u64(kv.second));
    out.push_back(kv);
  }
  return ok_status();
}

}  // namespace

Result<ChunkIndex> parse_chunk_index(std::span<const uint8_t> content, const std::string& where) {
  Cursor in(content, where + " (ChunkIndex)");
  ChunkIndex c;
  SLICT_RETURN_IF_ERROR(in.u64(c.message_start_time));
  SLICT_RETURN_IF_ERROR(in.u64(c.message_end_time));
  SLICT_RETURN_IF_ERROR(in.u64(c.chunk_start_offset));
  SLICT_RETURN_IF_ERROR(in.u64(c.chunk_length));
  SLICT_RETURN_IF_ERROR(parse_u16_u64_map(in, c.message_index_offsets));
  SLICT_RETURN_IF_ERROR(in.u64(c.message_index_length));
  SLICT_RETURN_IF_ERROR(in.string(c.compression));
  SLICT_RETURN_IF_ERROR(in.u64(c.compressed_size));
  SLICT_RETURN_IF_ERROR(in.u64(c.uncompressed_size));
  return c;
}

Result<Statistics> parse_statistics(std::span<const uint8_t> content, const std::string& where) {
  Cursor in(content, where + " (Statistics)");
  Statistics s;
  SLICT_RETURN_IF_ERROR(in.u64(s.message_count));
  SLICT_RETURN_IF_ERROR(in.u16(s.schema_count));
  SLICT_RETURN_IF_ERROR(in.u32(s.channel_count));
  SLICT_RETURN_IF_ERROR(in.u32(s.attachment_count));
  SLICT_RETURN_IF_ERROR(in.u32(s.metadata_count));
  SLICT_RETURN_IF_ERROR(in.u32(s.chunk_count));
  SLICT_RETURN_IF_ERROR(in.u64(s.message_start_time));
  SLICT_RETURN_IF_ERROR(in.u64(s.message_end_time));
  SLICT_RETURN_IF_ERROR(parse_u16_u64_map(in, s.channel_message_counts));
  return s;
}

Result<std::pair<uint16_t, uint64_t>> parse_message_index_count(std::span<const uint8_t> content,
                                                               const std::string& where) {
  Cursor in(content, where + " (MessageIndex)");
  uint16_t channel = 0;
  std::span<const uint8_t> entries;
  SLICT_RETURN_IF_ERROR(in.u16(channel));
  SLICT_RETURN_IF_ERROR(in.bytes(entries));
  if (entries.size() % 16 != 0) {
    return make_error(ErrorCode::kCorrupt, where + " (MessageIndex): " + std::to_string(entries.size()) +
                                               " bytes of entries is not a multiple of 16");
  }
  return std::pair<uint16_t, uint64_t>{channel, entries.size() / 16};
}

void RecordBuilder::begin(uint8_t opcode) {
  record_start_ = out_.size();
  out_.push_back(opcode);
  u64(0);
}

void RecordBuilder::end() {
  const uint64_t length = out_.size() - record_start_ - kRecordPrefix;
  for (size_t i = 0; i < 8; ++i) out_[record_start_ + 1 + i] = static_cast<uint8_t>(length >> (8 * i));
}

void RecordBuilder::string(const std::string& v) {
  u32(static_cast<uint32_t>(v.size()));
  out_.insert(out_.end(), v.begin(), v.end());
}

void RecordBuilder::bytes(std::span<const uint8_t> v, bool wide) {
  if (wide) {
    u64(v.size());
  } else {
    u32(static_cast<uint32_t>(v.size()));
  }
  out_.insert(out_.end(), v.begin(), v.end());
}

void RecordBuilder::open_sub() {
  sub_start_ = out_.size();
  u32(0);
}

void RecordBuilder::close_sub() {
  const auto length = static_cast<uint32_t>(out_.size() - sub_start_ - 4);
  for (size_t i = 0; i < 4; ++i) out_[sub_start_ + i] = static_cast<uint8_t>(length >> (8 * i));
}

}  // namespace slict::io::mcap
