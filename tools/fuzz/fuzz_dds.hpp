#pragma once
// Shared pieces of the targets for bytes that arrive over DDS: the input's first byte picks what the rest is
// (which message type, which conventions), the rest is the CDR of one sample (encapsulation header and
// body) as a Cyclone reader receives it (slict/dds/cdr_sample.hpp decodes it the way the reader does).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

namespace slict::fuzz {

/// The input split into its selector byte and the CDR that follows.
struct DdsInput {
  uint8_t selector = 0;
  std::span<const uint8_t> cdr;
};
inline bool split_input(const uint8_t* data, size_t size, DdsInput& out) {
  if (size < 1) return false;
  out.selector = data[0];
  out.cdr = std::span<const uint8_t>(data + 1, size - 1);
  return true;
}

/// Traps (a finding) when `ok` does not hold.
inline void require(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace slict::fuzz
