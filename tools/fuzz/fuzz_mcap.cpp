// libFuzzer target: open_mcap() on arbitrary bytes, then read every message and decode the bodies.
// The input goes to a memfd, so the reader sees a real file descriptor and path.
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <string>

#include "slict/io/bag_formats.hpp"
#include "slict/io/ros_msgs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const int fd = memfd_create("fuzz_mcap", MFD_CLOEXEC);
  if (fd < 0) return 0;
  if (size == 0 || write(fd, data, size) == static_cast<ssize_t>(size)) {
    auto reader = slict::io::open_mcap("/proc/self/fd/" + std::to_string(fd));
    if (reader.ok()) {
      (void)(*reader)->read({}, [](const slict::io::Message& m) {
        if (slict::io::is_imu_type(m.topic->type)) (void)slict::io::decode_imu(m.data, m.topic->encoding);
        if (slict::io::is_pointcloud2_type(m.topic->type)) (void)slict::io::decode_pointcloud2(m.data, m.topic->encoding);
        return slict::ok_status();
      });
    }
  }
  close(fd);
  return 0;
}
