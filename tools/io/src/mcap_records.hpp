#pragma once
// Private to slict_io: the MCAP container (https://mcap.dev/spec): magic, then records of
// {uint8 opcode, uint64 length, content}, all integers little-endian; strings and byte arrays carry a
// uint32 length (chunk records a uint64 one), maps and arrays a uint32 byte length. The file is
// Magic Header <data section> DataEnd <summary section> <summary offset section> Footer Magic.
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "slict/interfaces/status.hpp"

namespace slict::io::mcap {

inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
inline constexpr size_t kRecordPrefix = 9;                      // opcode + uint64 length
inline constexpr size_t kFooterContent = 20;                    // summary_start, summary_offset_start, crc
inline constexpr size_t kFooterRecord = kRecordPrefix + kFooterContent;

enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// CRC-32 (ISO-HDLC, as zlib), the checksum MCAP uses. `crc` continues an earlier value.
uint32_t crc32(std::span<const uint8_t> bytes, uint32_t crc = 0);

/// Bounds-checked little-endian reads over one record's content. `where` names the record in errors.
class Cursor {
 public:
  Cursor(std::span<const uint8_t> bytes, std::string where) : bytes_(bytes), where_(std::move(where)) {}
  Status u8(uint8_t& v);
  Status u16(uint16_t& v);
  Status u32(uint32_t& v);
  Status u64(uint64_t& v);
  Status string(std::string& v);
  /// A uint32-prefixed (or, with `wide`, uint64-prefixed) byte run, as a view into the record.
  Status bytes(std::span<const uint8_t>& v, bool wide = false);
  /// The content of a uint32-byte-length map or array, as a cursor of its own.
  Status sub(Cursor& v);
  std::span<const uint8_t> rest() const { return bytes_.subspan(pos_); }
  bool at_end() const { return pos_ == bytes_.size(); }

 private:
  Status need(uint64_t n, const char* item);
  template <class T>
  Status read_le(T& v);

  std::span<const uint8_t> bytes_;
  size_t pos_ = 0;
  std::string where_;
};

/// One record inside a buffer: its opcode, where it starts (in the buffer's own offsets) and its content.
struct RecordView {
  uint8_t opcode = 0;
  uint64_t offset = 0;
  std::span<const uint8_t> content;
  uint64_t total_size() const { return kRecordPrefix + content.size(); }
};

/// Splits `buffer` (records back to back) at `pos`; `base` is added to offsets in errors (file offset of
/// the buffer, or 0 inside a chunk), `where` names the buffer ("chunk at offset 1234").
Result<RecordView> next_record(std::span<const uint8_t> buffer, size_t pos, uint64_t base, const std::string& where);

struct Header {
  std::string profile;
  std::string library;
};

struct Footer {
  uint64_t summary_start = 0;
  uint64_t summary_offset_start = 0;
  uint32_t summary_crc = 0;
};

struct Schema {
  uint16_t id = 0;
  std::string name;
  std::string encoding;
  std::string data;
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
  std::vector<std::pair<std::string, std::string>> metadata;
};

struct MessageRecord {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  std::span<const uint8_t> data;
};

struct Chunk {
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint64_t uncompressed_size = 0;
  uint32_t uncompressed_crc = 0;
  std::string compression;
  std::span<const uint8_t> records;
};

struct ChunkIndex {
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint64_t chunk_start_offset = 0;
  uint64_t chunk_length = 0;
  std::vector<std::pair<uint16_t, uint64_t>> message_index_offsets;
  uint64_t message_index_length = 0;
  std::string compression;
  uint64_t compressed_size = 0;
  uint64_t uncompressed_size = 0;
};

struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0;
  uint32_t attachment_count = 0;
  uint32_t metadata_count = 0;
  uint32_t chunk_count = 0;
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  std::vector<std::pair<uint16_t, uint64_t>> channel_message_counts;
};

struct SummaryOffset {
  uint8_t group_opcode = 0;
  uint64_t group_start = 0;
  uint64_t group_length = 0;
};

/// Parsers of each record's content; `where` names the record ("record at offset 1234") in errors.
Result<Header> parse_header(std::span<const uint8_t> content, const std::string& where);
Result<Footer> parse_footer(std::span<const uint8_t> content, const std::string& where);
Result<Schema> parse_schema(std::span<const uint8_t> content, const std::string& where);
Result<Channel> parse_channel(std::span<const uint8_t> content, const std::string& where);
Result<MessageRecord> parse_message(std::span<const uint8_t> content, const std::string& where);
Result<Chunk> parse_chunk(std::span<const uint8_t> content, const std::string& where);
Result<ChunkIndex> parse_chunk_index(std::span<const uint8_t> content, const std::string& where);
Result<Statistics> parse_statistics(std::span<const uint8_t> content, const std::string& where);
/// The number of (log_time, offset) entries of a MessageIndex record, and its channel.
Result<std::pair<uint16_t, uint64_t>> parse_message_index_count(std::span<const uint8_t> content,
                                                               const std::string& where);

/// Appends records to a byte buffer: begin(op), the fields, end() patches the length.
class RecordBuilder {
 public:
  explicit RecordBuilder(std::vector<uint8_t>& out) : out_(out) {}
  void begin(uint8_t opcode);
  void end();
  void u8(uint8_t v) { out_.push_back(v); }
  void u16(uint16_t v) { le(v); }
  void u32(uint32_t v) { le(v); }
  void u64(uint64_t v) { le(v); }
  void string(const std::string& v);
  void bytes(std::span<const uint8_t> v, bool wide = false);
  /// Opens a uint32-byte-length map or array; close_sub() patches its length.
  void open_sub();
  void close_sub();

 private:
  template <class T>
  void le(T v) {
    for (size_t i = 0; i < sizeof(T); ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  std::vector<uint8_t>& out_;
  size_t record_start_ = 0;
  size_t sub_start_ = 0;
};

}  // namespace slict::io::mcap
