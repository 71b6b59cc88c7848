#pragma once
// Private to slict_io: the layers of the ROS 1 bag reader. BagFile reads byte ranges with bounds
// checks; the layout (connections and chunks) comes from the index or from scanning every record;
// a chunk is loaded (decompressed) one at a time and its records visited in file order.
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "rosbag1_format.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/io/bag_formats.hpp"

namespace slict::io::ros1_detail {

/// A read-only file with positional reads; every read past the end is a kTruncated error.
class BagFile {
 public:
  static Result<BagFile> open(const std::string& path);
  BagFile(BagFile&& other) noexcept;
  BagFile& operator=(BagFile&& other) noexcept;
  BagFile(const BagFile&) = delete;
  BagFile& operator=(const BagFile&) = delete;
  ~BagFile();

  uint64_t size() const { return size_; }
  /// Reads out.size() bytes at `offset`; `what` names the bytes in the error.
  Status read_at(uint64_t offset, std::span<uint8_t> out, const std::string& what) const;

 private:
  BagFile(int fd, uint64_t size, std::string path) : fd_(fd), size_(size), path_(std::move(path)) {}
  int fd_ = -1;
  uint64_t size_ = 0;
  std::string path_;
};

/// A record read from the file: header parsed, data located, and loaded only when asked.
struct FileRecord {
  uint64_t pos = 0;
  uint8_t op = 0;
  HeaderFields header;
  uint64_t data_pos = 0;
  uint32_t data_len = 0;
  std::vector<uint8_t> data;
  uint64_t end() const { return data_pos + data_len; }
};
Result<FileRecord> read_record_at(const BagFile& file, uint64_t pos, bool load_data);

struct Connection {
  uint32_t id = 0;
  std::string topic;
  std::string type;
  std::string md5sum;
  std::string definition;
};
/// A connection record: `header` has op, conn, topic; `data` is the connection header (type, md5sum, ...).
Result<Connection> parse_connection(const HeaderFields& header, std::span<const uint8_t> data);

/// Where a run of messages lives: a chunk record, or (when scanning) a run of loose top-level records.
struct ChunkRef {
  uint64_t record_pos = 0;  // file offset of the chunk record, or of the run's first record
  uint64_t data_pos = 0;    // file offset of the chunk data (compressed)
  uint64_t data_len = 0;
  uint32_t size = 0;  // decompressed bytes
  Compression compression = Compression::kNone;
  Time start;
  Time end;
  std::vector<std::pair<uint32_t, uint32_t>> conn_counts;  // connection id, messages
  uint64_t message_count() const;
};

/// What a bag holds: from its index, or recovered by scanning.
struct BagLayout {
  std::vector<Connection> connections;
  std::vector<ChunkRef> chunks;
  std::vector<std::string> warnings;
};
/// Reads the index at `index_pos` (conn_count connection records and chunk_count chunk infos) and
/// checks each chunk record it points to. Any error means the index cannot be used.
Result<BagLayout> read_index(const BagFile& file, uint64_t index_pos, uint32_t conn_count, uint32_t chunk_count);
/// Visits every record from `pos` on, decompressing chunks one at a time, as `rosbag reindex` does.
/// Stops at the first unreadable record with a warning; kUnsupported errors are returned.
Result<BagLayout> scan_records(const BagFile& file, uint64_t pos);

/// Loads the decompressed records of one chunk into `out` (exactly its size). `compressed` holds the
/// chunk's data meanwhile; both keep their memory from call to call.
Status load_chunk(const BagFile& file, const ChunkRef& chunk, std::vector<uint8_t>& compressed,
                  std::vector<uint8_t>& out);

struct ChunkVisitor {
  std::function<Status(const Connection&)> on_connection;
  /// conn id, record time, offset of the record in the chunk, message body
  std::function<Status(uint32_t, Time, size_t, std::span<const uint8_t>)> on_message;
};
/// Visits the records of a loaded chunk in order; errors name the chunk's file offset and the
/// record's offset in the decompressed data.
Status visit_chunk(std::span<const uint8_t> records, uint64_t chunk_pos, const ChunkVisitor& visitor);

/// A field value for an error message: printable ASCII, at most 40 characters.
std::string printable(const std::string& text);

}  // namespace slict::io::ros1_detail
