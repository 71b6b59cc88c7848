#pragma once
// Per-format entry points behind open_bag(), and the writers. Most code uses open_bag().
#include <memory>
#include <string>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/io/message_reader.hpp"

namespace slict::io {

Result<std::unique_ptr<MessageReader>> open_rosbag1(const std::string& path);
Result<std::unique_ptr<MessageReader>> open_mcap(const std::string& path);
/// A ROS 2 sqlite3 bag: the .db3 file or the folder holding it (with metadata.yaml).
Result<std::unique_ptr<MessageReader>> open_db3(const std::string& path);

enum class Compression { kNone, kBz2, kLz4, kZstd };

/// Writes a bag: add topics, then messages in any order (the writers index them); close() finishes the
/// file (index, summary) and reports any I/O error. A writer destroyed without close() closes itself.
class BagWriter {
 public:
  virtual ~BagWriter() = default;
  /// Returns a topic handle for write(). `encoding` must match the format (ROS 1 bag: kRos1; MCAP: kCdr).
  virtual Result<int> add_topic(const std::string& name, const std::string& type, const std::string& definition) = 0;
  virtual Status write(int topic, Time log_time, std::span<const uint8_t> data) = 0;
  virtual Status close() = 0;
};

/// ROS 1 bag v2.0. Supported compression: none, bz2, lz4. `chunk_size` in bytes (rosbag's default 768 KiB).
Result<std::unique_ptr<BagWriter>> create_rosbag1(const std::string& path, Compression compression,
                                                  size_t chunk_size = 768 * 1024);
/// MCAP, profile ros2, schema encoding ros2msg, message encoding cdr; compression none, lz4 or zstd.
Result<std::unique_ptr<BagWriter>> create_mcap(const std::string& path, Compression compression,
                                               size_t chunk_size = 1024 * 1024);

}  // namespace slict::io
