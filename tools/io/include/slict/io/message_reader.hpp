#pragma once
// The seam between bag formats and everything above them: a recorded dataset is a set of topics and
// a stream of serialised messages. ROS 1 bags, ROS 2 .db3 and MCAP all implement MessageReader.
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"

namespace slict::io {

/// How a message body is serialised.
enum class Encoding { kRos1, kCdr };

struct TopicInfo {
  std::string name;        // "/velodyne_points"
  std::string type;        // "sensor_msgs/PointCloud2" (ROS 1 style) or "sensor_msgs/msg/PointCloud2"
  std::string definition;  // message definition text, when the file stores it
  Encoding encoding = Encoding::kRos1;
  uint64_t message_count = 0;
};

struct Message {
  const TopicInfo* topic = nullptr;
  Time log_time;                     // the bag's record (receive) time
  std::span<const uint8_t> data;     // serialised body; CDR includes its 4-byte encapsulation header
};

class MessageReader {
 public:
  virtual ~MessageReader() = default;
  virtual const std::vector<TopicInfo>& topics() const = 0;
  virtual Time start_time() const = 0;
  virtual Time end_time() const = 0;
  /// "ros1 bag (lz4 chunks)", "mcap (zstd chunks)", "ros2 sqlite3"
  virtual std::string format_name() const = 0;
  /// Calls `fn` for every message on the topics in `topics` (all when empty), in log-time order
  /// (ties in file order). Stops at and returns the first error, from the file or from `fn`.
  virtual Status read(const std::vector<std::string>& topics, const std::function<Status(const Message&)>& fn) = 0;
  /// Problems that were recovered from (e.g. a missing index read by scanning), for the user.
  virtual const std::vector<std::string>& warnings() const = 0;
};

/// Opens any bag slict reads, by content (magic bytes), not by extension: a ROS 1 bag, an MCAP file, a
/// ROS 2 .db3 file, or a ROS 2 bag folder (metadata.yaml + .db3/.mcap).
Result<std::unique_ptr<MessageReader>> open_bag(const std::string& path);

}  // namespace slict::io
