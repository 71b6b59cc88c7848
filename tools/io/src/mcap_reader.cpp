// MCAP reader: topics and time range from the summary section (chunk indexes, statistics) when the
// file has one, otherwise from one linear scan of the data section (with a warning). Messages are read
// one chunk at a time and merged across chunks into log-time order.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "mcap_compression.hpp"
#include "mcap_records.hpp"
#include "slict/io/bag_formats.hpp"

namespace slict::io {
namespace {

using mcap::Op;

std::string at(uint64_t offset) { return "record at offset " + std::to_string(offset); }

/// A read-only file read by offset (pread), so chunk reads need no shared seek position.
class File {
 public:
  static Result<File> open(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return make_error(ErrorCode::kIo, path + ": cannot open: " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      return make_error(ErrorCode::kIo, path + ": not a regular file");
    }
    return File(fd, static_cast<uint64_t>(st.st_size));
  }
  File(File&& o) noexcept : fd_(std::exchange(o.fd_, -1)), size_(o.size_) {}
  File& operator=(File&&) = delete;
  File(const File&) = delete;
  ~File() {
    if (fd_ >= 0) ::close(fd_);
  }
  uint64_t size() const { return size_; }

  /// Reads exactly `n` bytes at `offset` into `out`.
  Status read_at(uint64_t offset, uint64_t n, std::vector<uint8_t>& out) const {
    if (offset > size_ || n > size_ - offset) {
      return make_error(ErrorCode::kTruncated, std::to_string(n) + " bytes at offset " + std::to_string(offset) +
                                                   " run past the end of the file (" + std::to_string(size_) +
                                                   " bytes)");
    }
    out.resize(static_cast<size_t>(n));
    size_t done = 0;
    while (done < n) {
      const ssize_t got = ::pread(fd_, out.data() + done, out.size() - done, static_cast<off_t>(offset + done));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) {
        return make_error(ErrorCode::kIo, "read of " + std::to_string(n) + " bytes at offset " +
                                              std::to_string(offset) + " failed: " +
                                              (got < 0 ? std::strerror(errno) : "unexpected end of file"));
      }
      done += static_cast<size_t>(got);
    }
    return ok_status();
  }

 private:
  File(int fd, uint64_t size) : fd_(fd), size_(size) {}
  int fd_ = -1;
  uint64_t size_ = 0;
};

Result<Time> to_time(uint64_t ns, uint64_t offset) {
  if (ns > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
    return make_error(ErrorCode::kCorrupt, at(offset) + ": log_time " + std::to_string(ns) + " is beyond int64 ns");
  }
  return Time::from_ns(static_cast<int64_t>(ns));
}

/// A chunk, or one message record outside chunks: the unit read() loads at once.
struct Block {
  uint64_t offset = 0;  // of the record's opcode in the file
  uint64_t length = 0;  // of the whole record
  Time start;           // no message in the block is earlier
  bool is_chunk = false;
  std::vector<uint16_t> channels;  // the channels it holds; empty when unknown
  std::optional<mcap::ChunkIndex> index;  // what the summary says of the chunk, checked when it is loaded
};

/// A Chunk record must agree with its ChunkIndex on times, compression and sizes.
Status check_against_index(const mcap::Chunk& chunk, const mcap::ChunkIndex& index, uint64_t offset) {
  if (chunk.message_start_time != index.message_start_time || chunk.message_end_time != index.message_end_time ||
      chunk.compression != index.compression || chunk.uncompressed_size != index.uncompressed_size ||
      chunk.records.size() != index.compressed_size) {
    return make_error(ErrorCode::kCorrupt, at(offset) + ": the Chunk record disagrees with its ChunkIndex "
                                                        "(times, compression or sizes)");
  }
  return ok_status();
}

/// Every message of a chunk lies in the chunk's [message_start_time, message_end_time].
Status check_in_chunk(const mcap::MessageRecord& m, const mcap::Chunk& chunk, uint64_t offset) {
  if (m.log_time < chunk.message_start_time || m.log_time > chunk.message_end_time) {
    return make_error(ErrorCode::kCorrupt, at(offset) + ": message log_time " + std::to_string(m.log_time) +
                                               " lies outside its chunk's time range");
  }
  return ok_status();
}

/// A message of a loaded block, waiting in the merge heap.
struct Pending {
  Time log_time;
  uint64_t block_offset = 0;
  uint64_t record_offset = 0;
  const TopicInfo* topic = nullptr;
  std::span<const uint8_t> data;
  std::shared_ptr<const std::vector<uint8_t>> buffer;  // keeps `data` alive
};

bool later(const Pending& a, const Pending& b) {
  if (a.log_time != b.log_time) return a.log_time > b.log_time;
  if (a.block_offset != b.block_offset) return a.block_offset > b.block_offset;
  return a.record_offset > b.record_offset;
}

class McapReader final : public MessageReader {
 public:
  static Result<std::unique_ptr<MessageReader>> open(const std::string& path) {
    SLICT_ASSIGN_OR_RETURN(File file, File::open(path));
    std::unique_ptr<McapReader> reader(new McapReader(path, std::move(file)));
    const Status status = reader->load();
    if (!status.ok()) return status.error().wrap(path);
    return std::unique_ptr<MessageReader>(std::move(reader));
  }

  const std::vector<TopicInfo>& topics() const override { return topics_; }
  Time start_time() const override { return start_; }
  Time end_time() const override { return end_; }
  std::string format_name() const override { return format_; }
  const std::vector<std::string>& warnings() const override { return warnings_; }

  Status read(const std::vector<std::string>& topics, const std::function<Status(const Message&)>& fn) override {
    const Status status = merge_blocks(wanted_channels(topics), fn);
    if (!status.ok()) return status.error().wrap(path_);
    return ok_status();
  }

 private:
  McapReader(std::string path, File file) : path_(std::move(path)), file_(std::move(file)) {}

  Status load();
  Status read_summary(const mcap::Footer& footer, uint64_t footer_offset, bool& indexed);
  Status use_chunk_indexes(const std::vector<mcap::ChunkIndex>& indexes, const mcap::Statistics* stats,
                           uint64_t data_end);
  Status count_from_message_indexes(const mcap::ChunkIndex& index);
  Status scan_data_section(uint64_t begin, uint64_t end, uint32_t crc_so_far);
  Status scan_chunk(const mcap::RecordView& record, uint64_t file_offset);
  Status note_message(const mcap::MessageRecord& m, uint64_t offset, Time& start, Time& end);
  Status add_channel(mcap::Channel channel, uint64_t offset);
  void build_topics();
  std::unordered_set<uint16_t> wanted_channels(const std::vector<std::string>& names) const;
  Status merge_blocks(const std::unordered_set<uint16_t>& wanted, const std::function<Status(const Message&)>& fn);
  Status load_block(const Block& block, const std::unordered_set<uint16_t>& wanted, std::vector<Pending>& heap);
  Result<std::span<const uint8_t>> chunk_records(const mcap::RecordView& record, uint64_t file_offset,
                                                 std::vector<uint8_t>& scratch);

  std::string path_;
  File file_;
  mcap::ChunkDecompressor decompressor_;
  std::map<uint16_t, mcap::Schema> schemas_;
  std::map<uint16_t, mcap::Channel> channels_;
  std::map<uint16_t, uint64_t> channel_counts_;
  std::set<std::string> compressions_;
  std::unordered_map<uint16_t, const TopicInfo*> channel_topic_;
  std::vector<TopicInfo> topics_;
  std::vector<Block> blocks_;
  Time start_;
  Time end_;
  bool any_message_ = false;
  std::string format_;
  std::vector<std::string> warnings_;
};

Status McapReader::load() {
  const uint64_t size = file_.size();
  constexpr uint64_t kMinSize = 2 * sizeof(mcap::kMagic) + mcap::kRecordPrefix + mcap::kFooterRecord;
  std::vector<uint8_t> head;
  SLICT_RETURN_IF_ERROR(file_.read_at(0, std::min<uint64_t>(size, sizeof(mcap::kMagic) + mcap::kRecordPrefix), head));
  if (head.size() < sizeof(mcap::kMagic) || !std::equal(std::begin(mcap::kMagic), std::end(mcap::kMagic), head.begin())) {
    return make_error(ErrorCode::kCorrupt, "does not start with the MCAP magic");
  }
  if (size < kMinSize) {
    return make_error(ErrorCode::kTruncated, "only " + std::to_string(size) + " bytes: too short for an MCAP file");
  }
  // Header record right after the magic.
  if (head[8] != Op::kHeader) return make_error(ErrorCode::kCorrupt, at(8) + ": expected a Header record");
  uint64_t header_length = 0;
  for (size_t i = 0; i < 8; ++i) header_length |= static_cast<uint64_t>(head[9 + i]) << (8 * i);
  if (header_length > size - 8 - mcap::kRecordPrefix) {
    return make_error(ErrorCode::kTruncated, at(8) + ": Header length " + std::to_string(header_length) +
                                                 " runs past the end of the file");
  }
  std::vector<uint8_t> header_bytes;
  SLICT_RETURN_IF_ERROR(file_.read_at(8, mcap::kRecordPrefix + header_length, header_bytes));
  SLICT_ASSIGN_OR_RETURN(mcap::Header header,
                         mcap::parse_header(std::span<const uint8_t>(header_bytes).subspan(mcap::kRecordPrefix), at(8)));
  if (header.profile != "ros2" && header.profile != "ros1" && !header.profile.empty()) {
    warnings_.push_back("MCAP profile \"" + header.profile + "\" (slict expects ros2 or ros1)");
  }
  const uint64_t data_begin = 8 + mcap::kRecordPrefix + header_length;
  uint32_t crc = mcap::crc32(std::span<const uint8_t>(mcap::kMagic));
  crc = mcap::crc32(header_bytes, crc);

  // Footer and closing magic at the end.
  std::vector<uint8_t> tail;
  const uint64_t footer_offset = size - sizeof(mcap::kMagic) - mcap::kFooterRecord;
  SLICT_RETURN_IF_ERROR(file_.read_at(footer_offset, mcap::kFooterRecord + sizeof(mcap::kMagic), tail));
  if (!std::equal(std::begin(mcap::kMagic), std::end(mcap::kMagic), tail.begin() + mcap::kFooterRecord)) {
    return make_error(ErrorCode::kTruncated, "the file (" + std::to_string(size) +
                                                 " bytes) does not end with the MCAP magic: truncated or unfinished");
  }
  SLICT_ASSIGN_OR_RETURN(mcap::RecordView footer_record, mcap::next_record(tail, 0, footer_offset, "file"));
  if (footer_record.opcode != Op::kFooter || footer_record.content.size() != mcap::kFooterContent) {
    return make_error(ErrorCode::kCorrupt, at(footer_offset) + ": expected a Footer record before the closing magic");
  }
  SLICT_ASSIGN_OR_RETURN(mcap::Footer footer, mcap::parse_footer(footer_record.content, at(footer_offset)));
  if (data_begin > footer_offset) return make_error(ErrorCode::kCorrupt, "the Header record overlaps the Footer");

  bool indexed = false;
  if (footer.summary_start != 0) {
    SLICT_RETURN_IF_ERROR(read_summary(footer, footer_offset, indexed));
  } else {
    warnings_.push_back("no summary section: read by scanning the data section");
  }
  if (!indexed) {
    SLICT_RETURN_IF_ERROR(scan_data_section(data_begin, footer.summary_start != 0 ? footer.summary_start : footer_offset, crc));
  }
  build_topics();
  std::sort(blocks_.begin(), blocks_.end(), [](const Block& a, const Block& b) {
    return a.start != b.start ? a.start < b.start : a.offset < b.offset;
  });
  std::string list;
  for (const std::string& c : compressions_) list += (list.empty() ? "" : ", ") + (c.empty() ? "uncompressed" : c);
  format_ = "mcap (" + (list.empty() ? std::string("no") : list) + " chunks)";
  return ok_status();
}

Status McapReader::read_summary(const mcap::Footer& footer, uint64_t footer_offset, bool& indexed) {
  if (footer.summary_start < 8 || footer.summary_start > footer_offset) {
    return make_error(ErrorCode::kCorrupt, "Footer summary_start " + std::to_string(footer.summary_start) +
                                               " is outside the file body [8, " + std::to_string(footer_offset) + "]");
  }
  std::vector<uint8_t> summary;
  // The summary CRC covers the summary and the Footer up to its own crc field.
  SLICT_RETURN_IF_ERROR(file_.read_at(footer.summary_start, footer_offset - footer.summary_start + mcap::kFooterRecord - 4, summary));
  if (footer.summary_crc != 0 && mcap::crc32(summary) != footer.summary_crc) {
    return make_error(ErrorCode::kCorrupt, "summary section CRC mismatch (Footer says " +
                                               std::to_string(footer.summary_crc) + ")");
  }
  summary.resize(static_cast<size_t>(footer_offset - footer.summary_start));
  std::vector<mcap::ChunkIndex> chunk_indexes;
  std::optional<mcap::Statistics> stats;
  for (size_t pos = 0; pos < summary.size();) {
    SLICT_ASSIGN_OR_RETURN(mcap::RecordView r, mcap::next_record(summary, pos, footer.summary_start, "summary section"));
    const uint64_t offset = footer.summary_start + pos;
    if (r.opcode == Op::kSchema) {
      SLICT_ASSIGN_OR_RETURN(mcap::Schema s, mcap::parse_schema(r.content, at(offset)));
      schemas_.emplace(s.id, std::move(s));
    } else if (r.opcode == Op::kChannel) {
      SLICT_ASSIGN_OR_RETURN(mcap::Channel c, mcap::parse_channel(r.content, at(offset)));
      channels_.emplace(c.id, std::move(c));
    } else if (r.opcode == Op::kChunkIndex) {
      SLICT_ASSIGN_OR_RETURN(mcap::ChunkIndex c, mcap::parse_chunk_index(r.content, at(offset)));
      chunk_indexes.push_back(std::move(c));
    } else if (r.opcode == Op::kStatistics) {
      SLICT_ASSIGN_OR_RETURN(mcap::Statistics s, mcap::parse_statistics(r.content, at(offset)));
      stats = std::move(s);
    }
    pos += static_cast<size_t>(r.total_size());
  }
  const bool empty_file = stats.has_value() && stats->message_count == 0;
  if (chunk_indexes.empty() && !empty_file) {
    if (!stats.has_value() || stats->chunk_count > 0) {
      warnings_.push_back("the summary section has no chunk index: read by scanning the data section");
    }
    return ok_status();
  }
  indexed = true;
  return use_chunk_indexes(chunk_indexes, stats ? &*stats : nullptr, footer.summary_start);
}

Status McapReader::use_chunk_indexes(const std::vector<mcap::ChunkIndex>& indexes, const mcap::Statistics* stats,
                                     uint64_t data_end) {
  for (const mcap::ChunkIndex& index : indexes) {
    if (index.chunk_start_offset < 8 || index.chunk_start_offset > data_end ||
        index.chunk_length > data_end - index.chunk_start_offset || index.chunk_length < mcap::kRecordPrefix) {
      return make_error(ErrorCode::kCorrupt, "ChunkIndex points at " + std::to_string(index.chunk_length) +
                                                 " bytes at offset " + std::to_string(index.chunk_start_offset) +
                                                 ", outside the data section (ends at " + std::to_string(data_end) + ")");
    }
    SLICT_ASSIGN_OR_RETURN(Time start, to_time(index.message_start_time, index.chunk_start_offset));
    SLICT_ASSIGN_OR_RETURN(Time end, to_time(index.message_end_time, index.chunk_start_offset));
    Block block{index.chunk_start_offset, index.chunk_length, start, true, {}, index};
    for (const auto& [channel, offset] : index.message_index_offsets) block.channels.push_back(channel);
    blocks_.push_back(std::move(block));
    compressions_.insert(index.compression);
    if (!any_message_ || start < start_) start_ = start;
    if (!any_message_ || end > end_) end_ = end;
    any_message_ = true;
    if (stats == nullptr) SLICT_RETURN_IF_ERROR(count_from_message_indexes(index));
  }
  if (stats != nullptr) {
    for (const auto& [channel, count] : stats->channel_message_counts) channel_counts_[channel] += count;
    if (stats->message_count > 0) {
      SLICT_ASSIGN_OR_RETURN(start_, to_time(stats->message_start_time, 0));
      SLICT_ASSIGN_OR_RETURN(end_, to_time(stats->message_end_time, 0));
    }
  }
  return ok_status();
}

Status McapReader::count_from_message_indexes(const mcap::ChunkIndex& index) {
  const uint64_t begin = index.chunk_start_offset + index.chunk_length;
  std::vector<uint8_t> bytes;
  SLICT_RETURN_IF_ERROR(file_.read_at(begin, index.message_index_length, bytes));
  for (size_t pos = 0; pos < bytes.size();) {
    SLICT_ASSIGN_OR_RETURN(mcap::RecordView r, mcap::next_record(bytes, pos, begin, "message indexes"));
    if (r.opcode == Op::kMessageIndex) {
      SLICT_ASSIGN_OR_RETURN(auto count, mcap::parse_message_index_count(r.content, at(begin + pos)));
      channel_counts_[count.first] += count.second;
    }
    pos += static_cast<size_t>(r.total_size());
  }
  return ok_status();
}

// Reads the data section record by record, checking its CRC against DataEnd; chunks are decompressed to
// find their channels, message counts and times.
Status McapReader::scan_data_section(uint64_t begin, uint64_t end, uint32_t crc) {
  std::vector<uint8_t> record_bytes;
  for (uint64_t offset = begin; offset < end;) {
    if (end - offset < mcap::kRecordPrefix) {
      return make_error(ErrorCode::kTruncated, at(offset) + ": data section ends inside a record prefix");
    }
    SLICT_RETURN_IF_ERROR(file_.read_at(offset, mcap::kRecordPrefix, record_bytes));
    uint64_t length = 0;
    for (size_t i = 0; i < 8; ++i) length |= static_cast<uint64_t>(record_bytes[1 + i]) << (8 * i);
    if (length > end - offset - mcap::kRecordPrefix) {
      return make_error(ErrorCode::kTruncated, at(offset) + " (opcode " + std::to_string(record_bytes[0]) +
                                                   ") of length " + std::to_string(length) +
                                                   " runs past the data section end " + std::to_string(end));
    }
    SLICT_RETURN_IF_ERROR(file_.read_at(offset, mcap::kRecordPrefix + length, record_bytes));
    SLICT_ASSIGN_OR_RETURN(mcap::RecordView r, mcap::next_record(record_bytes, 0, offset, "data section"));
    if (r.opcode == Op::kDataEnd) {
      mcap::Cursor in(r.content, at(offset) + " (DataEnd)");
      uint32_t expected = 0;
      SLICT_RETURN_IF_ERROR(in.u32(expected));
      if (expected != 0 && expected != crc) {
        return make_error(ErrorCode::kCorrupt, "data section CRC mismatch (DataEnd says " + std::to_string(expected) +
                                                   ", the data gives " + std::to_string(crc) + ")");
      }
      return ok_status();
    }
    crc = mcap::crc32(record_bytes, crc);
    if (r.opcode == Op::kSchema) {
      SLICT_ASSIGN_OR_RETURN(mcap::Schema s, mcap::parse_schema(r.content, at(offset)));
      schemas_.emplace(s.id, std::move(s));
    } else if (r.opcode == Op::kChannel) {
      SLICT_ASSIGN_OR_RETURN(mcap::Channel c, mcap::parse_channel(r.content, at(offset)));
      SLICT_RETURN_IF_ERROR(add_channel(std::move(c), offset));
    } else if (r.opcode == Op::kMessage) {
      SLICT_ASSIGN_OR_RETURN(mcap::MessageRecord m, mcap::parse_message(r.content, at(offset)));
      Time first = Time::from_ns(std::numeric_limits<int64_t>::max());
      Time last = Time::from_ns(std::numeric_limits<int64_t>::min());
      SLICT_RETURN_IF_ERROR(note_message(m, offset, first, last));
      blocks_.push_back(Block{offset, r.total_size(), first, false, {m.channel_id}, std::nullopt});
    } else if (r.opcode == Op::kChunk) {
      SLICT_RETURN_IF_ERROR(scan_chunk(r, offset));
    }
    offset += r.total_size();
  }
  return make_error(ErrorCode::kCorrupt, "the data section ends at offset " + std::to_string(end) +
                                             " without a DataEnd record");
}

Status McapReader::add_channel(mcap::Channel channel, uint64_t offset) {
  if (channel.schema_id != 0 && schemas_.find(channel.schema_id) == schemas_.end()) {
    return make_error(ErrorCode::kCorrupt, at(offset) + ": channel " + std::to_string(channel.id) + " (" +
                                               channel.topic + ") uses schema " + std::to_string(channel.schema_id) +
                                               ", which no earlier Schema record defines");
  }
  channels_.emplace(channel.id, std::move(channel));
  return ok_status();
}

Status McapReader::note_message(const mcap::MessageRecord& m, uint64_t offset, Time& start, Time& end) {
  if (channels_.find(m.channel_id) == channels_.end()) {
    return make_error(ErrorCode::kCorrupt, at(offset) + ": message on channel " + std::to_string(m.channel_id) +
                                               " before any Channel record defines it");
  }
  SLICT_ASSIGN_OR_RETURN(Time t, to_time(m.log_time, offset));
  ++channel_counts_[m.channel_id];
  if (!any_message_ || t < start_) start_ = t;
  if (!any_message_ || t > end_) end_ = t;
  any_message_ = true;
  start = std::min(start, t);
  end = std::max(end, t);
  return ok_status();
}

Status McapReader::scan_chunk(const mcap::RecordView& record, uint64_t file_offset) {
  std::vector<uint8_t> scratch;
  SLICT_ASSIGN_OR_RETURN(std::span<const uint8_t> records, chunk_records(record, file_offset, scratch));
  SLICT_ASSIGN_OR_RETURN(mcap::Chunk chunk, mcap::parse_chunk(record.content, at(file_offset)));
  compressions_.insert(chunk.compression);
  const std::string where = "chunk at offset " + std::to_string(file_offset);
  Time start = Time::from_ns(std::numeric_limits<int64_t>::max());
  Time end = Time::from_ns(std::numeric_limits<int64_t>::min());
  std::set<uint16_t> channels;
  for (size_t pos = 0; pos < records.size();) {
    SLICT_ASSIGN_OR_RETURN(mcap::RecordView r, mcap::next_record(records, pos, 0, where));
    const std::string inner = where + ", record at byte " + std::to_string(pos);
    if (r.opcode == Op::kSchema) {
      SLICT_ASSIGN_OR_RETURN(mcap::Schema s, mcap::parse_schema(r.content, inner));
      schemas_.emplace(s.id, std::move(s));
    } else if (r.opcode == Op::kChannel) {
      SLICT_ASSIGN_OR_RETURN(mcap::Channel c, mcap::parse_channel(r.content, inner));
      SLICT_RETURN_IF_ERROR(add_channel(std::move(c), file_offset));
    } else if (r.opcode == Op::kMessage) {
      SLICT_ASSIGN_OR_RETURN(mcap::MessageRecord m, mcap::parse_message(r.content, inner));
      SLICT_RETURN_IF_ERROR(check_in_chunk(m, chunk, file_offset));
      SLICT_RETURN_IF_ERROR(note_message(m, file_offset, start, end));
      channels.insert(m.channel_id);
    }
    pos += static_cast<size_t>(r.total_size());
  }
  if (!channels.empty()) {
    blocks_.push_back(
        Block{file_offset, record.total_size(), start, true, {channels.begin(), channels.end()}, std::nullopt});
  }
  return ok_status();
}

// The uncompressed records of a Chunk record, CRC-checked; they view `scratch` or the record itself.
Result<std::span<const uint8_t>> McapReader::chunk_records(const mcap::RecordView& record, uint64_t file_offset,
                                                           std::vector<uint8_t>& scratch) {
  SLICT_ASSIGN_OR_RETURN(mcap::Chunk chunk, mcap::parse_chunk(record.content, at(file_offset)));
  std::span<const uint8_t> records = chunk.records;
  if (!chunk.compression.empty()) {
    const Status status = decompressor_.decompress(chunk.compression, chunk.records, chunk.uncompressed_size, scratch);
    if (!status.ok()) return status.error().wrap(at(file_offset));
    records = scratch;
  } else if (chunk.uncompressed_size != chunk.records.size()) {
    return make_error(ErrorCode::kCorrupt, at(file_offset) + ": uncompressed chunk holds " +
                                               std::to_string(chunk.records.size()) + " bytes, its header says " +
                                               std::to_string(chunk.uncompressed_size));
  }
  if (chunk.uncompressed_crc != 0 && mcap::crc32(records) != chunk.uncompressed_crc) {
    return make_error(ErrorCode::kCorrupt, at(file_offset) + ": chunk CRC mismatch");
  }
  return records;
}

void McapReader::build_topics() {
  std::vector<std::pair<uint16_t, size_t>> assignment;
  for (const auto& entry : channels_) {
    const uint16_t id = entry.first;
    const mcap::Channel& channel = entry.second;  // not a structured binding: the lambda below captures it
    Encoding encoding{};
    if (channel.message_encoding == "cdr") {
      encoding = Encoding::kCdr;
    } else if (channel.message_encoding == "ros1") {
      encoding = Encoding::kRos1;
    } else {
      warnings_.push_back("topic " + channel.topic + ": message encoding \"" + channel.message_encoding +
                          "\" is not read (slict reads cdr and ros1)");
      continue;
    }
    const auto schema = schemas_.find(channel.schema_id);
    const std::string type = schema != schemas_.end() ? schema->second.name : "";
    const std::string definition = schema != schemas_.end() ? schema->second.data : "";
    auto same = std::find_if(topics_.begin(), topics_.end(), [&](const TopicInfo& t) {
      return t.name == channel.topic && t.type == type && t.encoding == encoding;
    });
    if (same == topics_.end()) same = topics_.insert(topics_.end(), TopicInfo{channel.topic, type, definition, encoding, 0});
    const auto count = channel_counts_.find(id);
    if (count != channel_counts_.end()) same->message_count += count->second;
    assignment.emplace_back(id, static_cast<size_t>(same - topics_.begin()));
  }
  for (const auto& [id, index] : assignment) channel_topic_[id] = &topics_[index];
}

std::unordered_set<uint16_t> McapReader::wanted_channels(const std::vector<std::string>& names) const {
  std::unordered_set<uint16_t> wanted;
  for (const auto& [id, topic] : channel_topic_) {
    if (names.empty() || std::find(names.begin(), names.end(), topic->name) != names.end()) wanted.insert(id);
  }
  return wanted;
}

// Loads blocks in start-time order and emits the earliest pending message while no unloaded block could
// hold an earlier one; with chunks that do not overlap in time, one chunk is in memory at a time.
Status McapReader::merge_blocks(const std::unordered_set<uint16_t>& wanted,
                                const std::function<Status(const Message&)>& fn) {
  std::vector<Pending> heap;
  size_t next = 0;
  while (true) {
    while (next < blocks_.size() && (heap.empty() || blocks_[next].start <= heap.front().log_time)) {
      SLICT_RETURN_IF_ERROR(load_block(blocks_[next], wanted, heap));
      ++next;
    }
    if (heap.empty()) return ok_status();
    std::pop_heap(heap.begin(), heap.end(), later);
    const Pending& p = heap.back();
    SLICT_RETURN_IF_ERROR(fn(Message{p.topic, p.log_time, p.data}));
    heap.pop_back();
  }
}

Status McapReader::load_block(const Block& block, const std::unordered_set<uint16_t>& wanted,
                              std::vector<Pending>& heap) {
  const bool needed = block.channels.empty() || std::any_of(block.channels.begin(), block.channels.end(),
                                                            [&](uint16_t c) { return wanted.count(c) > 0; });
  if (!needed) return ok_status();
  auto file_bytes = std::make_shared<std::vector<uint8_t>>();
  SLICT_RETURN_IF_ERROR(file_.read_at(block.offset, block.length, *file_bytes));
  SLICT_ASSIGN_OR_RETURN(mcap::RecordView record, mcap::next_record(*file_bytes, 0, block.offset, "file"));
  const uint8_t expected = block.is_chunk ? Op::kChunk : Op::kMessage;
  if (record.opcode != expected || record.total_size() != block.length) {
    return make_error(ErrorCode::kCorrupt, at(block.offset) + ": expected a " +
                                               (block.is_chunk ? "Chunk" : "Message") + " record of " +
                                               std::to_string(block.length) + " bytes (as indexed)");
  }
  auto push = [&](const mcap::MessageRecord& m, uint64_t offset,
                  std::shared_ptr<const std::vector<uint8_t>> buffer) -> Status {
    if (wanted.count(m.channel_id) == 0) return ok_status();
    SLICT_ASSIGN_OR_RETURN(Time t, to_time(m.log_time, block.offset));
    heap.push_back(Pending{t, block.offset, offset, channel_topic_.at(m.channel_id), m.data, std::move(buffer)});
    std::push_heap(heap.begin(), heap.end(), later);
    return ok_status();
  };
  if (!block.is_chunk) {
    SLICT_ASSIGN_OR_RETURN(mcap::MessageRecord m, mcap::parse_message(record.content, at(block.offset)));
    return push(m, 0, file_bytes);
  }
  SLICT_ASSIGN_OR_RETURN(mcap::Chunk chunk, mcap::parse_chunk(record.content, at(block.offset)));
  if (block.index) SLICT_RETURN_IF_ERROR(check_against_index(chunk, *block.index, block.offset));
  auto scratch = std::make_shared<std::vector<uint8_t>>();
  SLICT_ASSIGN_OR_RETURN(std::span<const uint8_t> records, chunk_records(record, block.offset, *scratch));
  std::shared_ptr<const std::vector<uint8_t>> owner = scratch->empty() ? file_bytes : scratch;
  const std::string where = "chunk at offset " + std::to_string(block.offset);
  for (size_t pos = 0; pos < records.size();) {
    SLICT_ASSIGN_OR_RETURN(mcap::RecordView r, mcap::next_record(records, pos, 0, where));
    if (r.opcode == Op::kMessage) {
      SLICT_ASSIGN_OR_RETURN(mcap::MessageRecord m,
                             mcap::parse_message(r.content, where + ", record at byte " + std::to_string(pos)));
      SLICT_RETURN_IF_ERROR(check_in_chunk(m, chunk, block.offset));
      SLICT_RETURN_IF_ERROR(push(m, pos, owner));
    }
    pos += static_cast<size_t>(r.total_size());
  }
  return ok_status();
}

}  // namespace

Result<std::unique_ptr<MessageReader>> open_mcap(const std::string& path) { return McapReader::open(path); }

}  // namespace slict::io
