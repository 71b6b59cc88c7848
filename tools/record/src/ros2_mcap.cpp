#include "ros2_mcap.hpp"

#include <algorithm>
#include <cstring>

// Cyclone's CDR stream writer (installed with its development headers; the same code serialises every sample
// a Cyclone writer sends).
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/q_protocol.h>

namespace slict::record {

std::vector<uint8_t> sample_to_cdr(const dds_topic_descriptor_t& type, const void* sample) {
  dds_ostreamLE_t os;
  dds_ostreamLE_init(&os, 0, CDR_ENC_VERSION_1);
  dds_stream_writeLE(&os, static_cast<const char*>(sample), type.m_ops);
  // Encapsulation: CDR_LE (0x00 0x01) and two option bytes of 0, as ROS 2 writes them.
  std::vector<uint8_t> out(4 + os.x.m_index, 0);
  out[1] = 0x01;
  std::memcpy(out.data() + 4, os.x.m_buffer, os.x.m_index);
  dds_ostreamLE_fini(&os);
  return out;
}

Result<std::unique_ptr<Ros2McapWriter>> Ros2McapWriter::create(const std::string& path, io::Compression compression) {
  std::unique_ptr<Ros2McapWriter> w(new Ros2McapWriter());
  SLICT_ASSIGN_OR_RETURN(w->writer_, io::create_mcap(path, compression));
  return w;
}

Result<int> Ros2McapWriter::add_topic(const std::string& topic, const std::string& ros2_type) {
  const RecordType* type = find_type(ros2_type);
  if (type == nullptr) {
    std::string known;
    for (const std::string& n : type_names()) known += (known.empty() ? "" : ", ") + n;
    return make_error(ErrorCode::kInvalidArgument,
                      "topic " + topic + ": unknown message type '" + ros2_type + "' (known: " + known + ")");
  }
  SLICT_ASSIGN_OR_RETURN(const int channel, writer_->add_topic(topic, type->name, type->definition));
  channels_.push_back(channel);
  channel_types_.push_back(type);
  return channel;
}

Status Ros2McapWriter::write_sample(int channel, Time log_time, const void* sample) {
  const auto it = std::find(channels_.begin(), channels_.end(), channel);
  if (it == channels_.end()) {
    return make_error(ErrorCode::kInvalidArgument, "no MCAP channel " + std::to_string(channel));
  }
  const RecordType* type = channel_types_[static_cast<size_t>(it - channels_.begin())];
  const std::vector<uint8_t> cdr = sample_to_cdr(*type->descriptor, sample);
  return writer_->write(channel, log_time, cdr);
}

Status Ros2McapWriter::write_cdr(int channel, Time log_time, std::span<const uint8_t> cdr) {
  return writer_->write(channel, log_time, cdr);
}

Status Ros2McapWriter::close() { return writer_->close(); }

}  // namespace slict::record
