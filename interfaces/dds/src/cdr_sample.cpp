#include "slict/dds/cdr_sample.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata_default.h>
#include <dds/ddsrt/endian.h>

#include <cstring>
#include <vector>

namespace slict::dds::detail {

namespace {

// Encapsulation identifiers (RTPS 2.3 10.5, DDS-XTypes 1.3 7.6.3.1.2), as the first two bytes read big-endian.
constexpr uint16_t kCdrBe = 0x0000, kCdrLe = 0x0001, kCdr2Be = 0x0010, kCdr2Le = 0x0011;
// The XCDR version as dds_stream_* take it (CDR_ENC_VERSION_1 of dds/ddsi/q_protocol.h).
constexpr uint32_t kXcdr1 = 1;

/// The sertype Cyclone makes of an idlc descriptor for a keyless type, as far as normalising and reading
/// a sample use it: the type's size, alignment, flags and marshalling ops. opt_size stays 0, so a sample is
/// always read field by field (Cyclone may copy a fixed-size type in one memcpy: the same result).
ddsi_sertype_default sertype_of(const dds_topic_descriptor_t* desc) {
  ddsi_sertype_default st;
  std::memset(&st, 0, sizeof(st));
  st.type.size = desc->m_size;
  st.type.align = desc->m_align;
  st.type.flagset = desc->m_flagset;
  st.type.ops.nops = dds_stream_countops(desc->m_ops, desc->m_nkeys, desc->m_keys);
  st.type.ops.ops = const_cast<uint32_t*>(desc->m_ops);
  return st;
}

}  // namespace

bool decode_cdr(std::span<const uint8_t> cdr, const dds_topic_descriptor_t* desc, void* sample) {
  if (cdr.size() < 4 || desc->m_nkeys != 0 || cdr.size() > UINT32_MAX) return false;
  const uint16_t id = static_cast<uint16_t>((cdr[0] << 8) | cdr[1]);
  uint32_t xcdr = 0;
  bool little = false;
  switch (id) {
    case kCdrBe: xcdr = kXcdr1; break;
    case kCdrLe: xcdr = kXcdr1; little = true; break;
    // XCDR2 is refused: the ROS 2 layout is plain CDR (XCDR1) only, and Cyclone 0.10.2's dds_stream_normalize
    // read and wrote past the end of an XCDR2 big-endian sensor_msgs/Imu body (fuzz_dds_sensors, seed
    // imu_xcdr2_big_endian; tests/dds/test_cdr_sample.cpp).
    case kCdr2Be:
    case kCdr2Le:
    default: return false;
  }
  const uint32_t padding = cdr[3] & 3u;
  const size_t body_size = cdr.size() - 4;
  if (padding > body_size) return false;
  // The body in its own buffer (normalising rewrites it in place), aligned as Cyclone's serdata is.
  std::vector<uint64_t> buffer((body_size + 7) / 8 + 1);  // never empty: Cyclone's arguments are non-null
  std::memcpy(buffer.data(), cdr.data() + 4, body_size);
  const uint32_t size = static_cast<uint32_t>(body_size - padding);
  const ddsi_sertype_default st = sertype_of(desc);
  const bool swap = little != (DDSRT_ENDIAN == DDSRT_LITTLE_ENDIAN);
  uint32_t actual = 0;
  if (!dds_stream_normalize(buffer.data(), size, swap, xcdr, &st, false, &actual)) return false;
  dds_istream_t is;
  dds_istream_init(&is, actual, buffer.data(), xcdr);
  dds_stream_read_sample(&is, sample, &st);
  dds_istream_fini(&is);
  return true;
}

std::vector<uint8_t> encode_cdr(const void* sample, const dds_topic_descriptor_t* desc) {
  const ddsi_sertype_default st = sertype_of(desc);
  dds_ostream_t os;
  dds_ostream_init(&os, 0, kXcdr1);
  const bool written = dds_stream_write_sample(&os, sample, &st);
  std::vector<uint8_t> out;
  if (written) {
    const uint32_t padding = (4 - os.m_index % 4) % 4;
    out.assign(4 + size_t{os.m_index} + padding, 0);
    out[1] = 0x01;  // CDR_LE
    out[3] = static_cast<uint8_t>(padding);
    std::memcpy(out.data() + 4, os.m_buffer, os.m_index);
  }
  dds_ostream_fini(&os);
  return out;
}

}  // namespace slict::dds::detail
