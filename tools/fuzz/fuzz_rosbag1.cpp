// libFuzzer target for the ROS 1 bag reader: the input is a bag file (held in a memfd, opened by
// path like any file); it is opened, every message read, and every body decoded as PointCloud2 and
// Imu. Any crash, hang, sanitizer report or allocation past libFuzzer's limit is a bug.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "slict/io/bag_formats.hpp"
#include "slict/io/message_reader.hpp"
#include "slict/io/ros_msgs.hpp"

namespace {

/// One in-memory file reused for every input.
int input_fd() {
  static const int fd = memfd_create("fuzz_rosbag1", 0);
  return fd;
}

bool store_input(const uint8_t* data, size_t size) {
  const int fd = input_fd();
  if (fd < 0 || ftruncate(fd, 0) != 0) return false;
  size_t done = 0;
  while (done < size) {
    const ssize_t n = pwrite(fd, data + done, size - done, static_cast<off_t>(done));
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (!store_input(data, size)) return 0;
  auto reader = slict::io::open_rosbag1("/proc/self/fd/" + std::to_string(input_fd()));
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
