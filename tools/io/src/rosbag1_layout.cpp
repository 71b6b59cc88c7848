// The layout of a ROS 1 bag (its connections and chunks): from the index at the end of the file, or,
// when that is missing or broken, by scanning every record from the start as `rosbag reindex` does.
#include <algorithm>
#include <map>
#include <unordered_set>

#include "rosbag1_bytes.hpp"
#include "rosbag1_reader_detail.hpp"

namespace slict::io::ros1_detail {
namespace {

constexpr uint32_t kChunkInfoVersion = 1;
/// Loose top-level message records are grouped into runs of at most this many bytes.
constexpr uint64_t kMaxLooseRunBytes = 8ull << 20;
/// The largest loose message record read (chunked bags have none; unclosed uncompressed ones do).
constexpr uint64_t kMaxLooseRecordBytes = 256ull << 20;

Result<ChunkRef> parse_chunk_info(const FileRecord& record) {
  SLICT_ASSIGN_OR_RETURN(const uint32_t version, record.header.u32("ver"));
  if (version != kChunkInfoVersion) {
    return make_error(ErrorCode::kUnsupported, "chunk info version " + std::to_string(version));
  }
  ChunkRef chunk;
  SLICT_ASSIGN_OR_RETURN(chunk.record_pos, record.header.u64("chunk_pos"));
  SLICT_ASSIGN_OR_RETURN(chunk.start, record.header.time("start_time"));
  SLICT_ASSIGN_OR_RETURN(chunk.end, record.header.time("end_time"));
  SLICT_ASSIGN_OR_RETURN(const uint32_t count, record.header.u32("count"));
  if (static_cast<uint64_t>(count) * 8 != record.data.size()) {
    return make_error(ErrorCode::kCorrupt, "chunk info lists " + std::to_string(count) + " connections in " +
                                               std::to_string(record.data.size()) + " bytes");
  }
  if (chunk.end < chunk.start) return make_error(ErrorCode::kCorrupt, "chunk info ends before it starts");
  chunk.conn_counts.reserve(count);
  for (uint32_t i = 0; i < count; ++i) {
    chunk.conn_counts.emplace_back(load_le<uint32_t>(record.data.data() + 8 * i),
                                   load_le<uint32_t>(record.data.data() + 8 * i + 4));
  }
  return chunk;
}

/// Fills in where the chunk's data is, from the chunk record's header.
Status locate_chunk(const BagFile& file, ChunkRef& chunk) {
  if (chunk.record_pos >= file.size()) {
    return make_error(ErrorCode::kCorrupt, "chunk at offset " + std::to_string(chunk.record_pos) +
                                               " lies past the end of the file (" + std::to_string(file.size()) +
                                               " bytes)");
  }
  SLICT_ASSIGN_OR_RETURN(const FileRecord record, read_record_at(file, chunk.record_pos, false));
  const std::string where = "chunk at offset " + std::to_string(chunk.record_pos);
  if (record.op != kOpChunk) {
    return make_error(ErrorCode::kCorrupt, where + " is a record with op " + std::to_string(record.op));
  }
  auto compression_field = record.header.string("compression");
  if (!compression_field.ok()) return compression_field.error().wrap(where);
  auto compression = parse_compression(printable(*compression_field));
  if (!compression.ok()) return compression.error().wrap(where);
  auto size = record.header.u32("size");
  if (!size.ok()) return size.error().wrap(where);
  chunk.compression = *compression;
  chunk.size = *size;
  chunk.data_pos = record.data_pos;
  chunk.data_len = record.data_len;
  return ok_status();
}

Status check_connections_known(const BagLayout& layout) {
  std::unordered_set<uint32_t> ids;
  for (const Connection& c : layout.connections) ids.insert(c.id);
  for (const ChunkRef& chunk : layout.chunks) {
    for (const auto& [conn, count] : chunk.conn_counts) {
      if (ids.count(conn) == 0) {
        return make_error(ErrorCode::kCorrupt, "chunk at offset " + std::to_string(chunk.record_pos) +
                                                   " has messages of connection " + std::to_string(conn) +
                                                   ", which has no connection record");
      }
    }
  }
  return ok_status();
}

}  // namespace

Result<BagLayout> read_index(const BagFile& file, uint64_t index_pos, uint32_t conn_count, uint32_t chunk_count) {
  const uint64_t records = static_cast<uint64_t>(conn_count) + chunk_count;
  if (index_pos >= file.size() || records * kMinRecordBytes > file.size() - index_pos) {
    return make_error(ErrorCode::kTruncated, "index at offset " + std::to_string(index_pos) + " with " +
                                                 std::to_string(records) + " records does not fit in the file (" +
                                                 std::to_string(file.size()) + " bytes)");
  }
  BagLayout layout;
  uint64_t pos = index_pos;
  for (uint64_t i = 0; i < records; ++i) {
    SLICT_ASSIGN_OR_RETURN(const FileRecord record, read_record_at(file, pos, true));
    const std::string where = "index record at offset " + std::to_string(pos);
    if (record.op == kOpConnection) {
      auto connection = parse_connection(record.header, record.data);
      if (!connection.ok()) return connection.error().wrap(where);
      layout.connections.push_back(std::move(connection).value());
    } else if (record.op == kOpChunkInfo) {
      auto chunk = parse_chunk_info(record);
      if (!chunk.ok()) return chunk.error().wrap(where);
      layout.chunks.push_back(std::move(chunk).value());
    } else {
      return make_error(ErrorCode::kCorrupt, where + " has op " + std::to_string(record.op) +
                                                 " (expected connection or chunk info)");
    }
    pos = record.end();
  }
  if (layout.connections.size() != conn_count || layout.chunks.size() != chunk_count) {
    return make_error(ErrorCode::kCorrupt, "index at offset " + std::to_string(index_pos) + " holds " +
                                               std::to_string(layout.connections.size()) + " connections and " +
                                               std::to_string(layout.chunks.size()) + " chunk infos, the bag header says " +
                                               std::to_string(conn_count) + " and " + std::to_string(chunk_count));
  }
  for (ChunkRef& chunk : layout.chunks) SLICT_RETURN_IF_ERROR(locate_chunk(file, chunk));
  SLICT_RETURN_IF_ERROR(check_connections_known(layout));
  return layout;
}

namespace {

/// Scan state: connections by id (the first record of an id wins), chunks found so far, and the
/// open run of loose top-level message records.
class Scanner {
 public:
  explicit Scanner(const BagFile& file) : file_(file) {}

  Result<BagLayout> run(uint64_t pos);

 private:
  Status on_record(const FileRecord& record);
  Status scan_chunk(const FileRecord& record);
  Status add_loose_message(const FileRecord& record);
  Status add_connection(const Connection& c);
  void close_run();
  static void count(ChunkRef& chunk, std::map<uint32_t, uint32_t>& counts, uint32_t conn, Time t);

  const BagFile& file_;
  BagLayout layout_;
  std::map<uint32_t, Connection> connections_;
  bool run_open_ = false;
  ChunkRef run_;
  std::map<uint32_t, uint32_t> run_counts_;
  std::vector<uint8_t> compressed_;  // buffers reused from chunk to chunk
  std::vector<uint8_t> records_;
};

void Scanner::count(ChunkRef& chunk, std::map<uint32_t, uint32_t>& counts, uint32_t conn, Time t) {
  const bool first = counts.empty();
  ++counts[conn];
  chunk.start = first ? t : std::min(chunk.start, t);
  chunk.end = first ? t : std::max(chunk.end, t);
}

Status Scanner::add_connection(const Connection& c) {
  connections_.emplace(c.id, c);
  return ok_status();
}

void Scanner::close_run() {
  if (!run_open_) return;
  run_.conn_counts.assign(run_counts_.begin(), run_counts_.end());
  if (!run_.conn_counts.empty()) layout_.chunks.push_back(run_);
  run_open_ = false;
  run_counts_.clear();
}

Status Scanner::scan_chunk(const FileRecord& record) {
  ChunkRef chunk;
  chunk.record_pos = record.pos;
  SLICT_RETURN_IF_ERROR(locate_chunk(file_, chunk));
  SLICT_RETURN_IF_ERROR(load_chunk(file_, chunk, compressed_, records_));
  const std::vector<uint8_t>& records = records_;
  std::map<uint32_t, uint32_t> counts;
  std::map<uint32_t, Connection> found;
  ChunkVisitor visitor;
  visitor.on_connection = [&](const Connection& c) {
    found.emplace(c.id, c);
    return ok_status();
  };
  visitor.on_message = [&](uint32_t conn, Time t, size_t, std::span<const uint8_t>) {
    count(chunk, counts, conn, t);
    return ok_status();
  };
  SLICT_RETURN_IF_ERROR(visit_chunk(records, chunk.record_pos, visitor));
  // Only a chunk that parsed whole contributes, so read() later sees exactly what was counted.
  for (const auto& [id, c] : found) connections_.emplace(id, c);
  chunk.conn_counts.assign(counts.begin(), counts.end());
  if (!chunk.conn_counts.empty()) layout_.chunks.push_back(std::move(chunk));
  return ok_status();
}

Status Scanner::add_loose_message(const FileRecord& record) {
  SLICT_ASSIGN_OR_RETURN(const uint32_t conn, record.header.u32("conn"));
  SLICT_ASSIGN_OR_RETURN(const Time t, record.header.time("time"));
  if (record.end() - record.pos > kMaxLooseRecordBytes) {
    return make_error(ErrorCode::kUnsupported, "a message record of " + std::to_string(record.data_len) +
                                                   " bytes outside any chunk");
  }
  if (run_open_ && record.end() - run_.data_pos > kMaxLooseRunBytes) close_run();
  if (!run_open_) {
    run_ = ChunkRef{};
    run_.record_pos = record.pos;
    run_.data_pos = record.pos;
    run_open_ = true;
  }
  run_.data_len = record.end() - run_.data_pos;
  run_.size = static_cast<uint32_t>(run_.data_len);
  count(run_, run_counts_, conn, t);
  return ok_status();
}

Status Scanner::on_record(const FileRecord& record) {
  switch (record.op) {
    case kOpChunk:
      close_run();
      return scan_chunk(record);
    case kOpConnection: {
      SLICT_ASSIGN_OR_RETURN(const FileRecord loaded, read_record_at(file_, record.pos, true));
      SLICT_ASSIGN_OR_RETURN(const Connection c, parse_connection(loaded.header, loaded.data));
      if (run_open_) {  // part of a loose run: read() skips it there
        run_.data_len = record.end() - run_.data_pos;
        run_.size = static_cast<uint32_t>(run_.data_len);
      }
      return add_connection(c);
    }
    case kOpMessageData:
      return add_loose_message(record);
    case kOpIndexData:
    case kOpChunkInfo:
      close_run();
      return ok_status();
    default:
      return make_error(ErrorCode::kCorrupt, "unexpected record op " + std::to_string(record.op));
  }
}

Result<BagLayout> Scanner::run(uint64_t pos) {
  while (pos < file_.size()) {
    auto record = read_record_at(file_, pos, false);
    Status status = record.ok() ? on_record(*record) : Status(record.error());
    if (!status.ok()) {
      if (status.error().code == ErrorCode::kUnsupported) return status.error();
      // A chunk whose data is bad is skipped when its record is intact; anything else ends the scan.
      if (record.ok() && record->op == kOpChunk) {
        layout_.warnings.push_back("skipped the chunk at byte offset " + std::to_string(pos) + ": " +
                                   status.error().message);
        pos = record->end();
        continue;
      }
      layout_.warnings.push_back("stopped scanning at byte offset " + std::to_string(pos) + " (" +
                                 std::to_string(file_.size() - pos) + " bytes left unread): " + status.error().message);
      break;
    }
    pos = record->end();
  }
  close_run();
  // Messages whose connection record was lost cannot be typed: drop them with a warning.
  std::vector<ChunkRef> kept;
  for (ChunkRef& chunk : layout_.chunks) {
    const bool known = std::all_of(chunk.conn_counts.begin(), chunk.conn_counts.end(),
                                   [&](const auto& cc) { return connections_.count(cc.first) > 0; });
    if (known) {
      kept.push_back(std::move(chunk));
    } else {
      layout_.warnings.push_back("skipped the chunk at byte offset " + std::to_string(chunk.record_pos) +
                                 ": it has messages of a connection with no connection record");
    }
  }
  layout_.chunks = std::move(kept);
  for (auto& [id, c] : connections_) layout_.connections.push_back(std::move(c));
  return std::move(layout_);
}

}  // namespace

Result<BagLayout> scan_records(const BagFile& file, uint64_t pos) { return Scanner(file).run(pos); }

}  // namespace slict::io::ros1_detail
