#pragma once
// Shared pieces of the libFuzzer targets whose reader takes a path: the input goes to one in-memory
// file (a memfd, reused for every input), opened by its /proc/self/fd path like any file.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "slict/io/message_reader.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::fuzz {

/// One memfd per name, made on first use and kept for the process.
class MemFile {
 public:
  explicit MemFile(const char* name) : fd_(memfd_create(name, 0)) {}
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;

  /// Replaces the contents with `size` bytes of `data`; the path to open, or nothing when the write failed.
  std::optional<std::string> store(const uint8_t* data, size_t size) {
    if (fd_ < 0 || ftruncate(fd_, 0) != 0) return std::nullopt;
    size_t done = 0;
    while (done < size) {
      const ssize_t n = pwrite(fd_, data + done, size - done, static_cast<off_t>(done));
      if (n <= 0) return std::nullopt;
      done += static_cast<size_t>(n);
    }
    return path();
  }
  std::string path() const { return "/proc/self/fd/" + std::to_string(fd_); }

 private:
  int fd_;
};

/// Reads every message of an opened bag and decodes each body whose topic type is Imu or PointCloud2
/// with the topic's encoding.
inline Status read_and_decode(io::MessageReader& reader) {
  return reader.read({}, [](const io::Message& m) {
    if (msgs::is_imu_type(m.topic->type)) (void)io::decode_imu(m.data, m.topic->encoding);
    if (msgs::is_pointcloud2_type(m.topic->type)) (void)io::decode_pointcloud2(m.data, m.topic->encoding);
    return ok_status();
  });
}

/// The whole target for a bag format: store the input, open it with `open` (path -> Result of a reader),
/// then read and decode everything. Nothing may crash, hang or trip a sanitizer.
template <class Open>
int fuzz_bag(MemFile& file, const uint8_t* data, size_t size, Open open) {
  const std::optional<std::string> path = file.store(data, size);
  if (!path) return 0;
  auto reader = open(*path);
  if (reader.ok()) (void)read_and_decode(**reader);
  return 0;
}

}  // namespace slict::fuzz
