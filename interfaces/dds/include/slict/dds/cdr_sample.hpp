#pragma once
// The CDR of a sample (4-byte encapsulation header, then the body) decoded into its IDL type the way a
// Cyclone reader does on reception: the header must name plain CDR (XCDR1, the ROS 2 layout) in either byte
// order (XCDR2 is refused: cdr_sample.cpp says why),
// the padding its options declare is left out, the body is checked and brought into native byte order
// (dds_stream_normalize, which refuses lengths past the end, unterminated strings, bad booleans), then read
// into a sample (dds_stream_read_sample) as dds_take hands it over. For the fuzzers and their regression
// tests: bytes from the network reach slict's decoders exactly so, without a domain or a socket.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "slict/dds/types.hpp"
#include "slict/interfaces/status.hpp"

namespace slict::dds {

namespace detail {
/// Decodes `cdr` into `sample` (zeroed, of `desc`'s type); false when Cyclone would drop the bytes.
bool decode_cdr(std::span<const uint8_t> cdr, const dds_topic_descriptor_t* desc, void* sample);
std::vector<uint8_t> encode_cdr(const void* sample, const dds_topic_descriptor_t* desc);
}  // namespace detail

/// The bytes a Cyclone writer sends for `sample`: little-endian plain CDR (XCDR1) with its encapsulation
/// header, padded to a multiple of 4 bytes with the padding declared in the header, as Cyclone does.
template <class T>
std::vector<uint8_t> encode_cdr(const T& sample) {
  return detail::encode_cdr(&sample, TypeSupport<T>::descriptor());
}

/// A decoded sample, freed (strings, sequences) with it.
template <class T>
class CdrSample {
 public:
  CdrSample() = default;
  CdrSample(const CdrSample&) = delete;
  CdrSample& operator=(const CdrSample&) = delete;
  ~CdrSample() { dds_sample_free(&sample_, TypeSupport<T>::descriptor(), DDS_FREE_CONTENTS); }

  /// Decodes `cdr`; an error when Cyclone would drop the sample (it never reaches a reader then).
  Status decode(std::span<const uint8_t> cdr) {
    dds_sample_free(&sample_, TypeSupport<T>::descriptor(), DDS_FREE_CONTENTS);
    sample_ = T{};
    if (!detail::decode_cdr(cdr, TypeSupport<T>::descriptor(), &sample_)) {
      dds_sample_free(&sample_, TypeSupport<T>::descriptor(), DDS_FREE_CONTENTS);
      sample_ = T{};
      return make_error(ErrorCode::kCorrupt, std::string("CDR of ") + TypeSupport<T>::descriptor()->m_typename +
                                                 " refused by the reader's checks");
    }
    return ok_status();
  }
  const T& get() const { return sample_; }

 private:
  T sample_{};
};

}  // namespace slict::dds
