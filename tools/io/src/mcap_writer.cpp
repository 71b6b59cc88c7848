// MCAP writer, profile ros2: Schema (ros2msg) and Channel (cdr) records as topics are added, messages in
// chunks (none, lz4 or zstd) each followed by its MessageIndex records, then DataEnd with the data CRC, a
// summary (schemas, channels, statistics, chunk indexes), summary offsets and the Footer with its CRC.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <memory>

#include "mcap_compression.hpp"
#include "mcap_records.hpp"
#include "slict/io/bag_formats.hpp"

namespace slict::io {
namespace {

/// A file written front to back, tracking the offset and (while `crc_on`) the CRC of what was written.
class Sink {
 public:
  static Result<Sink> create(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) return make_error(ErrorCode::kIo, path + ": cannot create: " + std::strerror(errno));
    return Sink(f, path);
  }
  Sink(Sink&& o) noexcept : file_(std::exchange(o.file_, nullptr)), path_(std::move(o.path_)) {}
  Sink& operator=(Sink&&) = delete;
  Sink(const Sink&) = delete;
  ~Sink() {
    if (file_ != nullptr) std::fclose(file_);
  }

  Status write(std::span<const uint8_t> bytes) {
    if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
      return make_error(ErrorCode::kIo, path_ + ": write failed at offset " + std::to_string(offset_) + ": " +
                                            std::strerror(errno));
    }
    offset_ += bytes.size();
    if (crc_on) crc = mcap::crc32(bytes, crc);
    return ok_status();
  }
  Status close() {
    std::FILE* f = std::exchange(file_, nullptr);
    if (f != nullptr && std::fclose(f) != 0) {
      return make_error(ErrorCode::kIo, path_ + ": close failed: " + std::strerror(errno));
    }
    return ok_status();
  }
  uint64_t offset() const { return offset_; }

  bool crc_on = true;
  uint32_t crc = 0;

 private:
  Sink(std::FILE* f, std::string path) : file_(f), path_(std::move(path)) {
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  }
  std::FILE* file_ = nullptr;
  std::string path_;
  uint64_t offset_ = 0;
};

struct ChannelInfo {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;
  uint32_t next_sequence = 0;
  uint64_t message_count = 0;
};

class McapWriter final : public BagWriter {
 public:
  McapWriter(Sink sink, Compression compression, size_t chunk_size)
      : sink_(std::move(sink)),
        compression_(compression == Compression::kLz4 ? "lz4" : compression == Compression::kZstd ? "zstd" : ""),
        chunk_size_(chunk_size) {}
  ~McapWriter() override { (void)close(); }

  Status start();
  Result<int> add_topic(const std::string& name, const std::string& type, const std::string& definition) override;
  Status write(int topic, Time log_time, std::span<const uint8_t> data) override;
  Status close() override;

 private:
  Status flush_chunk();
  Status write_record(const std::vector<uint8_t>& bytes) { return sink_.write(bytes); }
  void build_schema(std::vector<uint8_t>& out, const mcap::Schema& s) const;
  void build_channel(std::vector<uint8_t>& out, const ChannelInfo& c) const;
  Status write_summary();
  Status fail(Status status) {
    if (!status.ok() && error_.ok()) error_ = status;
    return status;
  }

  Sink sink_;
  std::string compression_;
  size_t chunk_size_;
  mcap::ChunkCompressor compressor_;
  std::vector<mcap::Schema> schemas_;
  std::vector<ChannelInfo> channels_;
  // The open chunk: its records, time range and per-channel (log_time, offset) index.
  std::vector<uint8_t> chunk_;
  uint64_t chunk_start_ = 0;
  uint64_t chunk_end_ = 0;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
  std::vector<uint8_t> compressed_;
  std::vector<mcap::ChunkIndex> chunk_indexes_;
  uint64_t message_count_ = 0;
  uint64_t start_ = 0;
  uint64_t end_ = 0;
  Status error_;
  bool closed_ = false;
};

Status McapWriter::start() {
  std::vector<uint8_t> out(std::begin(mcap::kMagic), std::end(mcap::kMagic));
  mcap::RecordBuilder b(out);
  b.begin(mcap::kHeader);
  b.string("ros2");
  b.string("slict");
  b.end();
  return fail(write_record(out));
}

void McapWriter::build_schema(std::vector<uint8_t>& out, const mcap::Schema& s) const {
  mcap::RecordBuilder b(out);
  b.begin(mcap::kSchema);
  b.u16(s.id);
  b.string(s.name);
  b.string(s.encoding);
  b.bytes(std::span(reinterpret_cast<const uint8_t*>(s.data.data()), s.data.size()));
  b.end();
}

void McapWriter::build_channel(std::vector<uint8_t>& out, const ChannelInfo& c) const {
  mcap::RecordBuilder b(out);
  b.begin(mcap::kChannel);
  b.u16(c.id);
  b.u16(c.schema_id);
  b.string(c.topic);
  b.string("cdr");
  b.open_sub();
  b.close_sub();
  b.end();
}

Result<int> McapWriter::add_topic(const std::string& name, const std::string& type, const std::string& definition) {
  if (closed_) return make_error(ErrorCode::kInvalidArgument, "add_topic after close");
  SLICT_RETURN_IF_ERROR(error_);
  if (channels_.size() >= std::numeric_limits<uint16_t>::max() - 1) {
    return make_error(ErrorCode::kUnsupported, "more than 65534 MCAP channels");
  }
  std::vector<uint8_t> out;
  uint16_t schema_id = 0;
  for (const mcap::Schema& s : schemas_) {
    if (s.name == type && s.data == definition) schema_id = s.id;
  }
  if (schema_id == 0) {
    schema_id = static_cast<uint16_t>(schemas_.size() + 1);
    schemas_.push_back(mcap::Schema{schema_id, type, "ros2msg", definition});
    build_schema(out, schemas_.back());
  }
  // Channel ids start at 1, like rosbag2's MCAP storage.
  channels_.push_back(ChannelInfo{static_cast<uint16_t>(channels_.size() + 1), schema_id, name, 0, 0});
  build_channel(out, channels_.back());
  SLICT_RETURN_IF_ERROR(fail(write_record(out)));
  return static_cast<int>(channels_.size() - 1);
}

Status McapWriter::write(int topic, Time log_time, std::span<const uint8_t> data) {
  if (closed_) return make_error(ErrorCode::kInvalidArgument, "write after close");
  SLICT_RETURN_IF_ERROR(error_);
  if (topic < 0 || static_cast<size_t>(topic) >= channels_.size()) {
    return make_error(ErrorCode::kInvalidArgument, "write to unknown topic handle " + std::to_string(topic));
  }
  if (log_time.ns() < 0) {
    return make_error(ErrorCode::kInvalidArgument, "MCAP log times are unsigned: " + log_time.to_string());
  }
  ChannelInfo& channel = channels_[static_cast<size_t>(topic)];
  const auto t = static_cast<uint64_t>(log_time.ns());
  if (chunk_index_.empty()) chunk_start_ = chunk_end_ = t;
  chunk_start_ = std::min(chunk_start_, t);
  chunk_end_ = std::max(chunk_end_, t);
  chunk_index_[channel.id].emplace_back(t, chunk_.size());
  mcap::RecordBuilder b(chunk_);
  b.begin(mcap::kMessage);
  b.u16(channel.id);
  b.u32(channel.next_sequence++);
  b.u64(t);
  b.u64(t);  // publish_time: the bag has no other
  chunk_.insert(chunk_.end(), data.begin(), data.end());
  b.end();
  ++channel.message_count;
  if (message_count_ == 0) start_ = end_ = t;
  start_ = std::min(start_, t);
  end_ = std::max(end_, t);
  ++message_count_;
  if (chunk_.size() >= chunk_size_) return fail(flush_chunk());
  return ok_status();
}

Status McapWriter::flush_chunk() {
  if (chunk_index_.empty()) return ok_status();
  std::span<const uint8_t> records = chunk_;
  if (!compression_.empty()) {
    SLICT_RETURN_IF_ERROR(compressor_.compress(compression_, chunk_, compressed_));
    records = compressed_;
  }
  mcap::ChunkIndex index;
  index.message_start_time = chunk_start_;
  index.message_end_time = chunk_end_;
  index.chunk_start_offset = sink_.offset();
  index.compression = compression_;
  index.compressed_size = records.size();
  index.uncompressed_size = chunk_.size();
  std::vector<uint8_t> head;
  mcap::RecordBuilder b(head);
  b.begin(mcap::kChunk);
  b.u64(chunk_start_);
  b.u64(chunk_end_);
  b.u64(chunk_.size());
  b.u32(mcap::crc32(chunk_));
  b.string(compression_);
  b.u64(records.size());
  // The record's length covers the records that follow the head.
  const uint64_t length = head.size() - mcap::kRecordPrefix + records.size();
  for (size_t i = 0; i < 8; ++i) head[1 + i] = static_cast<uint8_t>(length >> (8 * i));
  SLICT_RETURN_IF_ERROR(sink_.write(head));
  SLICT_RETURN_IF_ERROR(sink_.write(records));
  index.chunk_length = sink_.offset() - index.chunk_start_offset;

  std::vector<uint8_t> indexes;
  const uint64_t indexes_start = sink_.offset();
  for (const auto& [channel, entries] : chunk_index_) {
    index.message_index_offsets.emplace_back(channel, indexes_start + indexes.size());
    mcap::RecordBuilder ib(indexes);
    ib.begin(mcap::kMessageIndex);
    ib.u16(channel);
    ib.open_sub();
    for (const auto& [log_time, offset] : entries) {
      ib.u64(log_time);
      ib.u64(offset);
    }
    ib.close_sub();
    ib.end();
  }
  SLICT_RETURN_IF_ERROR(sink_.write(indexes));
  index.message_index_length = indexes.size();
  chunk_indexes_.push_back(std::move(index));
  chunk_.clear();
  chunk_index_.clear();
  return ok_status();
}

Status McapWriter::write_summary() {
  std::vector<uint8_t> out;
  struct Group {
    uint8_t opcode;
    uint64_t start;
    uint64_t length;
  };
  std::vector<Group> groups;
  const uint64_t summary_start = sink_.offset();
  auto group = [&](uint8_t opcode, auto&& build) {
    const size_t begin = out.size();
    build();
    if (out.size() > begin) groups.push_back(Group{opcode, summary_start + begin, out.size() - begin});
  };
  group(mcap::kSchema, [&] {
    for (const mcap::Schema& s : schemas_) build_schema(out, s);
  });
  group(mcap::kChannel, [&] {
    for (const ChannelInfo& c : channels_) build_channel(out, c);
  });
  group(mcap::kStatistics, [&] {
    mcap::RecordBuilder b(out);
    b.begin(mcap::kStatistics);
    b.u64(message_count_);
    b.u16(static_cast<uint16_t>(schemas_.size()));
    b.u32(static_cast<uint32_t>(channels_.size()));
    b.u32(0);  // attachments
    b.u32(0);  // metadata
    b.u32(static_cast<uint32_t>(chunk_indexes_.size()));
    b.u64(start_);
    b.u64(end_);
    b.open_sub();
    for (const ChannelInfo& c : channels_) {
      b.u16(c.id);
      b.u64(c.message_count);
    }
    b.close_sub();
    b.end();
  });
  group(mcap::kChunkIndex, [&] {
    for (const mcap::ChunkIndex& c : chunk_indexes_) {
      mcap::RecordBuilder b(out);
      b.begin(mcap::kChunkIndex);
      b.u64(c.message_start_time);
      b.u64(c.message_end_time);
      b.u64(c.chunk_start_offset);
      b.u64(c.chunk_length);
      b.open_sub();
      for (const auto& [channel, offset] : c.message_index_offsets) {
        b.u16(channel);
        b.u64(offset);
      }
      b.close_sub();
      b.u64(c.message_index_length);
      b.string(c.compression);
      b.u64(c.compressed_size);
      b.u64(c.uncompressed_size);
      b.end();
    }
  });
  const uint64_t summary_offset_start = summary_start + out.size();
  for (const Group& g : groups) {
    mcap::RecordBuilder b(out);
    b.begin(mcap::kSummaryOffset);
    b.u8(g.opcode);
    b.u64(g.start);
    b.u64(g.length);
    b.end();
  }
  mcap::RecordBuilder b(out);
  b.begin(mcap::kFooter);
  b.u64(summary_start);
  b.u64(summary_offset_start);
  b.u32(0);
  b.end();
  // The summary CRC covers the summary through the Footer's summary_offset_start field.
  const uint32_t summary_crc = mcap::crc32(std::span(out).first(out.size() - 4));
  for (size_t i = 0; i < 4; ++i) out[out.size() - 4 + i] = static_cast<uint8_t>(summary_crc >> (8 * i));
  out.insert(out.end(), std::begin(mcap::kMagic), std::end(mcap::kMagic));
  return sink_.write(out);
}

Status McapWriter::close() {
  if (closed_) return error_;
  closed_ = true;
  if (error_.ok()) error_ = flush_chunk();
  if (error_.ok()) {
    std::vector<uint8_t> out;
    mcap::RecordBuilder b(out);
    b.begin(mcap::kDataEnd);
    b.u32(sink_.crc);
    b.end();
    sink_.crc_on = false;
    error_ = sink_.write(out);
  }
  if (error_.ok()) error_ = write_summary();
  const Status closed = sink_.close();
  if (error_.ok()) error_ = closed;
  return error_;
}

}  // namespace

Result<std::unique_ptr<BagWriter>> create_mcap(const std::string& path, Compression compression, size_t chunk_size) {
  if (compression == Compression::kBz2) {
    return make_error(ErrorCode::kUnsupported, path + ": MCAP chunks are none, lz4 or zstd, not bz2");
  }
  SLICT_ASSIGN_OR_RETURN(Sink sink, Sink::create(path));
  auto writer = std::make_unique<McapWriter>(std::move(sink), compression, chunk_size);
  SLICT_RETURN_IF_ERROR(writer->start());
  return std::unique_ptr<BagWriter>(std::move(writer));
}

}  // namespace slict::io
