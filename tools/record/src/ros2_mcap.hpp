#pragma once
// An MCAP file of ROS 2 messages as `ros2 bag record` writes it (profile ros2, ros2msg schemas, cdr messages),
// which Foxglove Studio opens and `ros2 bag play` plays: what slict_record writes from DDS and slict_offline
// --mcap writes from a run. Types are those of record_types.hpp (their idlc descriptors and ros2msg texts).
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "record_types.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/io/bag_formats.hpp"

namespace slict::record {

/// A C sample of an idlc type (slict_idl) in plain CDR (XCDR1, little endian) with its 4-byte encapsulation
/// header, serialised by Cyclone's own CDR stream writer: the bytes a DDS writer of that type sends.
std::vector<uint8_t> sample_to_cdr(const dds_topic_descriptor_t& type, const void* sample);

class Ros2McapWriter {
 public:
  static Result<std::unique_ptr<Ros2McapWriter>> create(const std::string& path,
                                                        io::Compression compression = io::Compression::kNone);
  /// A channel for `topic` ("/slict/odometry") of `ros2_type` ("nav_msgs/msg/Odometry"); an unknown type is an
  /// error listing the known ones.
  Result<int> add_topic(const std::string& topic, const std::string& ros2_type);
  /// A C sample of the channel's type, serialised with sample_to_cdr.
  Status write_sample(int channel, Time log_time, const void* sample);
  /// Serialised CDR (encapsulation header included), stored as it is.
  Status write_cdr(int channel, Time log_time, std::span<const uint8_t> cdr);
  /// Finishes the file (summary, footer); reports any I/O error.
  Status close();

 private:
  Ros2McapWriter() = default;
  std::unique_ptr<io::BagWriter> writer_;
  std::vector<const RecordType*> channel_types_;  // by channel handle order
  std::vector<int> channels_;
};

}  // namespace slict::record
