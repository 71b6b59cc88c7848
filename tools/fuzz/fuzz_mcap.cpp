// libFuzzer target: open_mcap() on arbitrary bytes (held in a memfd, opened by path), then read every
// message and decode the Imu and PointCloud2 bodies.
#include <cstdint>

#include "fuzz_input.hpp"
#include "slict/io/bag_formats.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static slict::fuzz::MemFile file("fuzz_mcap");
  return slict::fuzz::fuzz_bag(file, data, size, [](const std::string& path) { return slict::io::open_mcap(path); });
}
