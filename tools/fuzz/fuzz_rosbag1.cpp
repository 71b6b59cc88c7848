// libFuzzer target for the ROS 1 bag reader: the input is a bag file (held in a memfd, opened by
// path like any file); it is opened, every message read, and every body decoded as PointCloud2 and
// Imu. Any crash, hang, sanitizer report or allocation past libFuzzer's limit is a bug.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "slict/io/bag_formats.hpp"
#include "slict/io/message_reader.hpp"
#include "slict/io/msg_encoding.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static slict::fuzz::MemFile file("fuzz_rosbag1");
  const auto path = file.store(data, size);
  if (!path) return 0;
  auto reader = slict::io::open_rosbag1(*path);
  if (!reader.ok()) return 0;
  uint64_t counted = 0;
  for (const slict::io::TopicInfo& topic : (*reader)->topics()) counted += topic.message_count;
  (void)(*reader)->format_name();
  (void)(*reader)->start_time();
  uint64_t delivered = 0;
  const slict::Status status = (*reader)->read({}, [&](const slict::io::Message& m) {
    ++delivered;
    (void)slict::io::decode_pointcloud2(m.data, slict::io::Encoding::kRos1);
    (void)slict::io::decode_imu(m.data, slict::io::Encoding::kRos1);
    return slict::ok_status();
  });
  // A read that succeeds delivers exactly what open counted.
  if (status.ok() && delivered != counted) __builtin_trap();
  return 0;
}
