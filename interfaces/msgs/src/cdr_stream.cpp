// Plain CDR reader and writer (see cdr_stream.hpp).
#include "cdr_stream.hpp"

#include <string>

namespace slict::msgs::cdr {

Result<Reader> Reader::open(std::span<const uint8_t> body, const char* what) {
  if (body.size() < kHeaderSize) {
    return make_error(ErrorCode::kTruncated, std::string(what) + ": CDR body of " + std::to_string(body.size()) +
                                                 " bytes has no 4-byte encapsulation header");
  }
  if (body[0] != 0x00 || body[1] > 0x01) {
    return make_error(ErrorCode::kUnsupported, std::string(what) + ": CDR encapsulation " + std::to_string(body[0]) +
                                                   "," + std::to_string(body[1]) +
                                                   " is not plain CDR (0,0 big-endian or 0,1 little-endian)");
  }
  const bool little = body[1] == 0x01;
  return Reader(body, little != (std::endian::native == std::endian::little), what);
}

Status Reader::need(size_t n, const char* item) const {
  if (body_.size() - pos_ < n) {
    return make_error(ErrorCode::kTruncated, std::string(what_) + ": " + item + " of " + std::to_string(n) +
                                                 " bytes at offset " + std::to_string(pos_) + " runs past the end (" +
                                                 std::to_string(body_.size()) + " bytes)");
  }
  return ok_status();
}

Status Reader::align(size_t n) {
  const size_t pad = (n - (pos_ - kHeaderSize) % n) % n;
  SLICT_RETURN_IF_ERROR(need(pad, "alignment padding"));
  pos_ += pad;
  return ok_status();
}

Status Reader::read(bool& out) {
  SLICT_RETURN_IF_ERROR(need(1, "a bool"));
  out = body_[pos_++] != 0;
  return ok_status();
}

Status Reader::read_string(std::string& out) {
  uint32_t length = 0;
  SLICT_RETURN_IF_ERROR(read(length));
  SLICT_RETURN_IF_ERROR(need(length, "a string"));
  if (length == 0) {  // not what CDR writers emit, but unambiguous: the empty string
    out.clear();
    return ok_status();
  }
  const auto* chars = reinterpret_cast<const char*>(body_.data() + pos_);
  if (chars[length - 1] != '\0') {
    return make_error(ErrorCode::kCorrupt, std::string(what_) + ": string of " + std::to_string(length) +
                                               " bytes at offset " + std::to_string(pos_) + " has no terminating NUL");
  }
  out.assign(chars, length - 1);
  pos_ += length;
  return ok_status();
}

Status Reader::read_count(uint32_t& count, size_t min_element_bytes) {
  SLICT_RETURN_IF_ERROR(read(count));
  if (min_element_bytes > 0 && (body_.size() - pos_) / min_element_bytes < count) {
    return make_error(ErrorCode::kTruncated, std::string(what_) + ": sequence of " + std::to_string(count) +
                                                 " elements at offset " + std::to_string(pos_) +
                                                 " cannot fit in the " + std::to_string(body_.size() - pos_) +
                                                 " bytes left");
  }
  return ok_status();
}

Status Reader::read_bytes(std::vector<uint8_t>& out) {
  uint32_t count = 0;
  SLICT_RETURN_IF_ERROR(read_count(count, 1));
  out.assign(body_.begin() + static_cast<std::ptrdiff_t>(pos_),
             body_.begin() + static_cast<std::ptrdiff_t>(pos_ + count));
  pos_ += count;
  return ok_status();
}

void Writer::write_string(const std::string& s) {
  write(static_cast<uint32_t>(s.size() + 1));
  out_.insert(out_.end(), s.begin(), s.end());
  out_.push_back(0);
}

void Writer::write_bytes(std::span<const uint8_t> bytes) {
  write(static_cast<uint32_t>(bytes.size()));
  out_.insert(out_.end(), bytes.begin(), bytes.end());
}

}  // namespace slict::msgs::cdr
