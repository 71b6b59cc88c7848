// create_rosbag1: writes a ROS 1 bag v2.0 as rosbag does. Layout: the version line, the bag header
// record padded to 4096 bytes (rewritten on close with index_pos, conn_count, chunk_count), then per
// chunk a chunk record (connection records the first time a connection is used, message records)
// followed by one index data record per connection in it; at index_pos all connection records and
// one chunk info per chunk.
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>

#include "rosbag1_bytes.hpp"
#include "rosbag1_format.hpp"
#include "slict/io/bag_formats.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::io {
namespace {

using ros1_detail::HeaderBuilder;

constexpr uint32_t kIndexVersion = 1;
constexpr uint32_t kChunkInfoVersion = 1;

struct IndexEntry {
  Time t;
  uint32_t offset = 0;  // of the message record in the decompressed chunk
};

struct Connection {
  std::string topic;
  std::string type;
  std::string definition;
  std::vector<uint8_t> header;  // the connection header: topic, type, md5sum, message_definition
  bool written = false;         // its connection record is in some chunk already
};

struct ChunkInfo {
  uint64_t pos = 0;
  Time start;
  Time end;
  std::map<uint32_t, uint32_t> counts;
};

/// "sensor_msgs/msg/Imu" -> "sensor_msgs/Imu"; ROS 1 names pass unchanged.
std::string ros1_type_name(const std::string& type) {
  const size_t slash = type.find("/msg/");
  return slash == std::string::npos ? type : type.substr(0, slash) + "/" + type.substr(slash + 5);
}

class Rosbag1Writer final : public BagWriter {
 public:
  Rosbag1Writer(std::FILE* file, std::string path, Compression compression, size_t chunk_size)
      : file_(file), path_(std::move(path)), compression_(compression), chunk_size_(chunk_size) {}
  ~Rosbag1Writer() override { (void)close(); }

  Status start();
  Result<int> add_topic(const std::string& name, const std::string& type, const std::string& definition) override;
  Status write(int topic, Time log_time, std::span<const uint8_t> data) override;
  Status close() override;

 private:
  Status put(std::span<const uint8_t> bytes);
  Status put_record(const std::vector<uint8_t>& header, std::span<const uint8_t> data);
  Status put_bag_header(uint64_t index_pos);
  Status flush_chunk();
  Status finish();

  std::FILE* file_;
  std::string path_;
  Compression compression_;
  size_t chunk_size_;
  uint64_t pos_ = 0;
  bool closed_ = false;
  std::vector<Connection> connections_;
  std::vector<uint8_t> chunk_;  // records of the open chunk, uncompressed
  ChunkInfo chunk_info_;
  std::map<uint32_t, std::vector<IndexEntry>> chunk_index_;
  std::vector<ChunkInfo> chunks_;
};

Status Rosbag1Writer::put(std::span<const uint8_t> bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    return make_error(ErrorCode::kIo, "writing " + path_ + " at offset " + std::to_string(pos_) +
                                          " failed: " + std::strerror(errno));
  }
  pos_ += bytes.size();
  return ok_status();
}

Status Rosbag1Writer::put_record(const std::vector<uint8_t>& header, std::span<const uint8_t> data) {
  std::vector<uint8_t> record;
  record.reserve(header.size() + 8 + data.size());
  ros1_detail::append_record(record, header, data);
  return put(record);
}

Status Rosbag1Writer::put_bag_header(uint64_t index_pos) {
  HeaderBuilder header;
  header.add_u8("op", ros1_detail::kOpBagHeader)
      .add_u64("index_pos", index_pos)
      .add_u32("conn_count", static_cast<uint32_t>(connections_.size()))
      .add_u32("chunk_count", static_cast<uint32_t>(chunks_.size()));
  // rosbag pads with spaces so that header + data take 4096 bytes.
  const std::vector<uint8_t> padding(ros1_detail::kBagHeaderPaddedSize - header.bytes().size(), ' ');
  return put_record(header.bytes(), padding);
}

Status Rosbag1Writer::start() {
  SLICT_RETURN_IF_ERROR(put(std::span(reinterpret_cast<const uint8_t*>(ros1_detail::kBagMagic.data()),
                                      ros1_detail::kBagMagic.size())));
  return put_bag_header(0);
}

Result<int> Rosbag1Writer::add_topic(const std::string& name, const std::string& type, const std::string& definition) {
  if (closed_) return make_error(ErrorCode::kInvalidArgument, path_ + ": add_topic after close");
  if (name.empty() || type.empty()) {
    return make_error(ErrorCode::kInvalidArgument, path_ + ": a topic needs a name and a type");
  }
  const std::string ros1_type = ros1_type_name(type);
  std::string text = definition;
  std::string md5 = "*";
  if (msgs::is_pointcloud2_type(type)) {
    md5 = kPointCloud2Md5;
    if (text.empty()) text = pointcloud2_definition_ros1();
  } else if (msgs::is_imu_type(type)) {
    md5 = kImuMd5;
    if (text.empty()) text = imu_definition_ros1();
  }
  for (size_t i = 0; i < connections_.size(); ++i) {
    if (connections_[i].topic != name) continue;
    if (connections_[i].type == ros1_type && connections_[i].definition == text) return static_cast<int>(i);
    return make_error(ErrorCode::kInvalidArgument, path_ + ": topic " + name + " was added with type " +
                                                       connections_[i].type + ", now " + ros1_type);
  }
  if (connections_.size() >= static_cast<size_t>(std::numeric_limits<int>::max())) {
    return make_error(ErrorCode::kInvalidArgument, path_ + ": too many topics");
  }
  Connection c{name, ros1_type, text, {}, false};
  HeaderBuilder header;
  header.add("topic", name).add("type", ros1_type).add("md5sum", md5).add("message_definition", text);
  c.header = header.bytes();
  connections_.push_back(std::move(c));
  return static_cast<int>(connections_.size() - 1);
}

Status Rosbag1Writer::write(int topic, Time log_time, std::span<const uint8_t> data) {
  if (closed_) return make_error(ErrorCode::kInvalidArgument, path_ + ": write after close");
  if (topic < 0 || static_cast<size_t>(topic) >= connections_.size()) {
    return make_error(ErrorCode::kInvalidArgument, path_ + ": no topic handle " + std::to_string(topic));
  }
  if (!ros1_detail::fits_ros1_time(log_time)) {
    return make_error(ErrorCode::kInvalidArgument, path_ + ": time " + log_time.to_string() +
                                                       " does not fit ROS 1 time (uint32 seconds since 1970)");
  }
  const auto conn = static_cast<uint32_t>(topic);
  Connection& c = connections_[static_cast<size_t>(topic)];
  // A chunk's size is a uint32: close the open chunk first if this record would overflow it.
  const uint64_t record_bound = data.size() + 64 + (c.written ? 0 : c.header.size() + c.topic.size() + 64);
  if (record_bound > std::numeric_limits<uint32_t>::max()) {
    return make_error(ErrorCode::kInvalidArgument, path_ + ": a message of " + std::to_string(data.size()) +
                                                       " bytes does not fit a chunk");
  }
  if (chunk_.size() + record_bound > std::numeric_limits<uint32_t>::max()) SLICT_RETURN_IF_ERROR(flush_chunk());
  if (!c.written) {
    HeaderBuilder header;
    header.add_u8("op", ros1_detail::kOpConnection).add_u32("conn", conn).add("topic", c.topic);
    ros1_detail::append_record(chunk_, header.bytes(), c.header);
    c.written = true;
  }
  const bool first = chunk_info_.counts.empty();
  chunk_info_.start = first ? log_time : std::min(chunk_info_.start, log_time);
  chunk_info_.end = first ? log_time : std::max(chunk_info_.end, log_time);
  ++chunk_info_.counts[conn];
  chunk_index_[conn].push_back(IndexEntry{log_time, static_cast<uint32_t>(chunk_.size())});
  HeaderBuilder header;
  header.add_u8("op", ros1_detail::kOpMessageData).add_u32("conn", conn).add_time("time", log_time);
  ros1_detail::append_record(chunk_, header.bytes(), data);
  if (chunk_.size() >= chunk_size_) return flush_chunk();
  return ok_status();
}

Status Rosbag1Writer::flush_chunk() {
  if (chunk_info_.counts.empty() && chunk_.empty()) return ok_status();
  SLICT_ASSIGN_OR_RETURN(const std::vector<uint8_t> compressed, ros1_detail::compress_chunk(compression_, chunk_));
  chunk_info_.pos = pos_;
  HeaderBuilder header;
  header.add_u8("op", ros1_detail::kOpChunk)
      .add("compression", ros1_detail::compression_name(compression_))
      .add_u32("size", static_cast<uint32_t>(chunk_.size()));
  SLICT_RETURN_IF_ERROR(put_record(header.bytes(), compressed));
  for (auto& [conn, entries] : chunk_index_) {
    std::stable_sort(entries.begin(), entries.end(), [](const IndexEntry& a, const IndexEntry& b) { return a.t < b.t; });
    std::vector<uint8_t> data;
    ros1_detail::ByteSink sink(data);
    for (const IndexEntry& e : entries) {
      sink.put(static_cast<uint32_t>(e.t.sec_part()));
      sink.put(static_cast<uint32_t>(e.t.nsec_part()));
      sink.put(e.offset);
    }
    HeaderBuilder index;
    index.add_u8("op", ros1_detail::kOpIndexData)
        .add_u32("ver", kIndexVersion)
        .add_u32("conn", conn)
        .add_u32("count", static_cast<uint32_t>(entries.size()));
    SLICT_RETURN_IF_ERROR(put_record(index.bytes(), data));
  }
  chunks_.push_back(std::move(chunk_info_));
  chunk_info_ = ChunkInfo{};
  chunk_index_.clear();
  chunk_.clear();
  return ok_status();
}

Status Rosbag1Writer::finish() {
  SLICT_RETURN_IF_ERROR(flush_chunk());
  const uint64_t index_pos = pos_;
  for (size_t i = 0; i < connections_.size(); ++i) {
    HeaderBuilder header;
    header.add_u8("op", ros1_detail::kOpConnection)
        .add_u32("conn", static_cast<uint32_t>(i))
        .add("topic", connections_[i].topic);
    SLICT_RETURN_IF_ERROR(put_record(header.bytes(), connections_[i].header));
  }
  for (const ChunkInfo& chunk : chunks_) {
    std::vector<uint8_t> data;
    ros1_detail::ByteSink sink(data);
    for (const auto& [conn, count] : chunk.counts) {
      sink.put(conn);
      sink.put(count);
    }
    HeaderBuilder header;
    header.add_u8("op", ros1_detail::kOpChunkInfo)
        .add_u32("ver", kChunkInfoVersion)
        .add_u64("chunk_pos", chunk.pos)
        .add_time("start_time", chunk.start)
        .add_time("end_time", chunk.end)
        .add_u32("count", static_cast<uint32_t>(chunk.counts.size()));
    SLICT_RETURN_IF_ERROR(put_record(header.bytes(), data));
  }
  if (std::fseek(file_, static_cast<long>(ros1_detail::kBagMagic.size()), SEEK_SET) != 0) {
    return make_error(ErrorCode::kIo, "seeking in " + path_ + " failed: " + std::strerror(errno));
  }
  pos_ = ros1_detail::kBagMagic.size();
  return put_bag_header(index_pos);
}

Status Rosbag1Writer::close() {
  if (closed_) return ok_status();
  closed_ = true;
  Status status = finish();
  if (std::fclose(file_) != 0 && status.ok()) {
    status = make_error(ErrorCode::kIo, "closing " + path_ + " failed: " + std::strerror(errno));
  }
  file_ = nullptr;
  return status;
}

}  // namespace

Result<std::unique_ptr<BagWriter>> create_rosbag1(const std::string& path, Compression compression, size_t chunk_size) {
  if (compression == Compression::kZstd) {
    return make_error(ErrorCode::kInvalidArgument, path + ": ROS 1 bags have no zstd chunks (none, bz2 or lz4)");
  }
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return make_error(ErrorCode::kIo, "cannot create '" + path + "': " + std::strerror(errno));
  auto writer = std::make_unique<Rosbag1Writer>(file, path, compression, std::max<size_t>(chunk_size, 1));
  SLICT_RETURN_IF_ERROR(writer->start());
  return std::unique_ptr<BagWriter>(std::move(writer));
}

}  // namespace slict::io
