#pragma once
// Private to slict_msgs: plain CDR (XCDR1) as ROS 2 (rmw_cyclonedds, rosbag2) writes it. A body starts with a
// 4-byte encapsulation header {0x00, kind, options[2]}: kind 0x00 = CDR_BE, 0x01 = CDR_LE. Primitives are
// aligned to their size (8 at most) relative to the first byte after that header; strings are a uint32
// length that counts the terminating NUL, then the bytes and the NUL; sequences are a uint32 count.
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "slict/interfaces/status.hpp"

namespace slict::msgs::cdr {

inline constexpr size_t kHeaderSize = 4;

/// Reads one CDR body. Every read checks the remaining length and names the byte offset on failure.
class Reader {
 public:
  /// Checks the encapsulation header; `what` names the message type in errors.
  static Result<Reader> open(std::span<const uint8_t> body, const char* what);

  template <class T>
  Status read(T& out) {
    static_assert(std::is_arithmetic_v<T>);
    SLICT_RETURN_IF_ERROR(align(sizeof(T)));
    SLICT_RETURN_IF_ERROR(need(sizeof(T), "a number"));
    std::memcpy(&out, body_.data() + pos_, sizeof(T));
    if (swap_) out = byteswap(out);
    pos_ += sizeof(T);
    return ok_status();
  }
  Status read(bool& out);
  Status read_string(std::string& out);
  /// A sequence length, checked against the bytes left assuming each element takes `min_element_bytes`.
  Status read_count(uint32_t& count, size_t min_element_bytes);
  Status read_bytes(std::vector<uint8_t>& out);
  template <class T, size_t N>
  Status read_array(T (&out)[N]) {
    for (T& v : out) SLICT_RETURN_IF_ERROR(read(v));
    return ok_status();
  }

 private:
  Reader(std::span<const uint8_t> body, bool swap, const char* what) : body_(body), swap_(swap), what_(what) {}
  Status align(size_t n);
  Status need(size_t n, const char* item) const;
  template <class T>
  static T byteswap(T v) {
    using U = std::conditional_t<sizeof(T) == 1, uint8_t,
              std::conditional_t<sizeof(T) == 2, uint16_t, std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>>;
    U u;
    std::memcpy(&u, &v, sizeof(T));
    if constexpr (sizeof(T) == 2) u = static_cast<U>(__builtin_bswap16(u));
    if constexpr (sizeof(T) == 4) u = __builtin_bswap32(u);
    if constexpr (sizeof(T) == 8) u = __builtin_bswap64(u);
    std::memcpy(&v, &u, sizeof(T));
    return v;
  }

  std::span<const uint8_t> body_;
  size_t pos_ = kHeaderSize;
  bool swap_ = false;
  const char* what_;
};

/// Writes one little-endian CDR body (header 00 01 00 00).
class Writer {
 public:
  Writer() : out_{0x00, 0x01, 0x00, 0x00} {}
  explicit Writer(size_t reserve) : Writer() { out_.reserve(reserve + kHeaderSize); }

  template <class T>
  void write(T v) {
    static_assert(std::is_arithmetic_v<T> && std::endian::native == std::endian::little);
    align(sizeof(T));
    const size_t at = out_.size();
    out_.resize(at + sizeof(T));
    std::memcpy(out_.data() + at, &v, sizeof(T));
  }
  void write(bool v) { out_.push_back(v ? 1 : 0); }
  void write_string(const std::string& s);
  void write_bytes(std::span<const uint8_t> bytes);
  template <class T, size_t N>
  void write_array(const T (&values)[N]) {
    for (const T& v : values) write(v);
  }
  std::vector<uint8_t> finish() && { return std::move(out_); }

 private:
  void align(size_t n) {
    const size_t rel = out_.size() - kHeaderSize;
    out_.resize(out_.size() + (n - rel % n) % n, 0);
  }
  std::vector<uint8_t> out_;
};

}  // namespace slict::msgs::cdr
