// Byte-level access for the ROS 1 bag reader: positional file reads, records read from the file,
// connection records, and the records inside a loaded chunk.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "rosbag1_bytes.hpp"
#include "rosbag1_reader_detail.hpp"

namespace slict::io::ros1_detail {

Result<BagFile> BagFile::open(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return make_error(ErrorCode::kIo, "cannot open '" + path + "': " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return make_error(ErrorCode::kIo, "'" + path + "' is not a regular file");
  }
  return BagFile(fd, static_cast<uint64_t>(st.st_size), path);
}

BagFile::BagFile(BagFile&& other) noexcept : fd_(other.fd_), size_(other.size_), path_(std::move(other.path_)) {
  other.fd_ = -1;
}

BagFile& BagFile::operator=(BagFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    size_ = other.size_;
    path_ = std::move(other.path_);
    other.fd_ = -1;
  }
  return *this;
}

BagFile::~BagFile() {
  if (fd_ >= 0) ::close(fd_);
}

Status BagFile::read_at(uint64_t offset, std::span<uint8_t> out, const std::string& what) const {
  if (offset > size_ || out.size() > size_ - offset) {
    return make_error(ErrorCode::kTruncated, what + ": " + std::to_string(out.size()) + " bytes at offset " +
                                                 std::to_string(offset) + " run past the end of the file (" +
                                                 std::to_string(size_) + " bytes)");
  }
  size_t done = 0;
  while (done < out.size()) {
    const ssize_t n = ::pread(fd_, out.data() + done, out.size() - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      return make_error(ErrorCode::kIo, what + ": reading " + path_ + " at offset " + std::to_string(offset + done) +
                                            " failed" + (n < 0 ? std::string(": ") + std::strerror(errno) : ""));
    }
    done += static_cast<size_t>(n);
  }
  return ok_status();
}

namespace {

Result<uint32_t> read_u32_at(const BagFile& file, uint64_t pos, const std::string& what) {
  uint8_t raw[4];
  SLICT_RETURN_IF_ERROR(file.read_at(pos, raw, what));
  return load_le<uint32_t>(raw);
}

}  // namespace

Result<FileRecord> read_record_at(const BagFile& file, uint64_t pos, bool load_data) {
  const std::string where = "record at offset " + std::to_string(pos);
  FileRecord record;
  record.pos = pos;
  SLICT_ASSIGN_OR_RETURN(const uint32_t header_len, read_u32_at(file, pos, where + ": header length"));
  if (header_len > file.size() - pos - 4 || file.size() - pos - 4 - header_len < 4) {
    return make_error(ErrorCode::kTruncated, where + ": header of " + std::to_string(header_len) +
                                                 " bytes runs past the end of the file (" +
                                                 std::to_string(file.size()) + " bytes)");
  }
  std::vector<uint8_t> header(header_len);
  SLICT_RETURN_IF_ERROR(file.read_at(pos + 4, header, where + ": header"));
  SLICT_ASSIGN_OR_RETURN(record.data_len, read_u32_at(file, pos + 4 + header_len, where + ": data length"));
  record.data_pos = pos + 8 + header_len;
  if (record.data_len > file.size() - record.data_pos) {
    return make_error(ErrorCode::kTruncated, where + ": data of " + std::to_string(record.data_len) +
                                                 " bytes runs past the end of the file (" +
                                                 std::to_string(file.size()) + " bytes)");
  }
  auto fields = HeaderFields::parse(header);
  if (!fields.ok()) return fields.error().wrap(where);
  record.header = std::move(fields).value();
  auto op = record.header.u8("op");
  if (!op.ok()) return op.error().wrap(where);
  record.op = *op;
  if (load_data) {
    record.data.resize(record.data_len);
    SLICT_RETURN_IF_ERROR(file.read_at(record.data_pos, record.data, where + ": data"));
  }
  return record;
}

Result<Connection> parse_connection(const HeaderFields& header, std::span<const uint8_t> data) {
  Connection c;
  SLICT_ASSIGN_OR_RETURN(c.id, header.u32("conn"));
  SLICT_ASSIGN_OR_RETURN(c.topic, header.string("topic"));
  auto fields = HeaderFields::parse(data);
  if (!fields.ok()) return fields.error().wrap("connection " + std::to_string(c.id) + " header");
  SLICT_ASSIGN_OR_RETURN(c.type, fields->string("type"));
  if (const std::string* md5 = fields->find("md5sum")) c.md5sum = *md5;
  if (const std::string* definition = fields->find("message_definition")) c.definition = *definition;
  return c;
}

uint64_t ChunkRef::message_count() const {
  uint64_t n = 0;
  for (const auto& [conn, count] : conn_counts) n += count;
  return n;
}

Status load_chunk(const BagFile& file, const ChunkRef& chunk, std::vector<uint8_t>& compressed,
                  std::vector<uint8_t>& out) {
  const std::string where = "chunk at offset " + std::to_string(chunk.record_pos);
  if (chunk.compression == Compression::kNone) {
    if (chunk.data_len != chunk.size) {
      return make_error(ErrorCode::kCorrupt, where + ": uncompressed data of " + std::to_string(chunk.data_len) +
                                                 " bytes, its header says " + std::to_string(chunk.size));
    }
    out.resize(chunk.data_len);
    return file.read_at(chunk.data_pos, out, where + ": data");
  }
  compressed.resize(chunk.data_len);
  SLICT_RETURN_IF_ERROR(file.read_at(chunk.data_pos, compressed, where + ": data"));
  Status status = decompress_chunk(chunk.compression, compressed, chunk.size, out);
  if (!status.ok()) return status.error().wrap(where);
  return ok_status();
}

namespace {

Status visit_record(const RecordView& record, const ChunkVisitor& visitor, size_t pos) {
  SLICT_ASSIGN_OR_RETURN(const uint8_t op, record.header.u8("op"));
  if (op == kOpConnection) {
    SLICT_ASSIGN_OR_RETURN(const Connection c, parse_connection(record.header, record.data));
    return visitor.on_connection ? visitor.on_connection(c) : ok_status();
  }
  if (op == kOpMessageData) {
    SLICT_ASSIGN_OR_RETURN(const uint32_t conn, record.header.u32("conn"));
    SLICT_ASSIGN_OR_RETURN(const Time t, record.header.time("time"));
    return visitor.on_message ? visitor.on_message(conn, t, pos, record.data) : ok_status();
  }
  return make_error(ErrorCode::kCorrupt, "record with op " + std::to_string(op) + " (only connection and message "
                                         "records belong in a chunk)");
}

}  // namespace

Status visit_chunk(std::span<const uint8_t> records, uint64_t chunk_pos, const ChunkVisitor& visitor) {
  size_t pos = 0;
  while (pos < records.size()) {
    auto record = parse_record(records, pos);
    if (!record.ok()) return record.error().wrap("chunk at offset " + std::to_string(chunk_pos));
    Status status = visit_record(*record, visitor, pos);
    if (!status.ok()) {
      return status.error().wrap("chunk at offset " + std::to_string(chunk_pos) + ", decompressed offset " +
                                 std::to_string(pos));
    }
    pos = record->end;
  }
  return ok_status();
}

std::string printable(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    if (out.size() >= 40) {
      out += "...";
      break;
    }
    out += (ch >= 0x20 && ch < 0x7f) ? ch : '?';
  }
  return out;
}

}  // namespace slict::io::ros1_detail
