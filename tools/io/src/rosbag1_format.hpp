#pragma once
// Private to slict_io: the pieces of the ROS 1 bag v2.0 format shared by the reader and the writer.
// A record is [uint32 header_len][header][uint32 data_len][data]; a header is a sequence of
// [uint32 field_len]["name=value"] fields, values binary little-endian.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/io/bag_formats.hpp"

namespace slict::io::ros1_detail {

inline constexpr std::string_view kBagMagic = "#ROSBAG V2.0\n";
/// rosbag pads the bag header record's header + data to this many bytes so it can be rewritten in place.
inline constexpr size_t kBagHeaderPaddedSize = 4096;
/// The smallest possible record: two length fields.
inline constexpr size_t kMinRecordBytes = 8;

enum Op : uint8_t {
  kOpMessageData = 0x02,
  kOpBagHeader = 0x03,
  kOpIndexData = 0x04,
  kOpChunk = 0x05,
  kOpChunkInfo = 0x06,
  kOpConnection = 0x07,
};

/// The fields of one record header (or of a connection record's data), in file order.
class HeaderFields {
 public:
  /// Parses `bytes`; errors name the field and its offset relative to `bytes`.
  static Result<HeaderFields> parse(std::span<const uint8_t> bytes);

  /// The last field named `name` (rosbag keeps the last of duplicates), or nullptr.
  const std::string* find(std::string_view name) const;
  Result<std::string> string(std::string_view name) const;
  Result<uint8_t> u8(std::string_view name) const;
  Result<uint32_t> u32(std::string_view name) const;
  Result<uint64_t> u64(std::string_view name) const;
  /// ROS 1 time: uint32 sec, uint32 nsec.
  Result<Time> time(std::string_view name) const;

  const std::vector<std::pair<std::string, std::string>>& fields() const { return fields_; }

 private:
  template <class T>
  Result<T> fixed(std::string_view name) const;

  std::vector<std::pair<std::string, std::string>> fields_;
};

/// Builds a header: append fields, then take bytes().
class HeaderBuilder {
 public:
  HeaderBuilder& add(std::string_view name, std::string_view value);
  HeaderBuilder& add_u8(std::string_view name, uint8_t v);
  HeaderBuilder& add_u32(std::string_view name, uint32_t v);
  HeaderBuilder& add_u64(std::string_view name, uint64_t v);
  HeaderBuilder& add_time(std::string_view name, Time t);
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};

/// A record parsed from memory (a decompressed chunk).
struct RecordView {
  HeaderFields header;
  std::span<const uint8_t> data;
  size_t end = 0;  // offset just past the record
};
/// Parses the record starting at `pos` of `buffer`; errors name the offset within `buffer`.
Result<RecordView> parse_record(std::span<const uint8_t> buffer, size_t pos);

/// Appends one record (header bytes, then data) to `out`.
void append_record(std::vector<uint8_t>& out, const std::vector<uint8_t>& header, std::span<const uint8_t> data);

/// ROS 1 time as rosbag packs it: false when `t` is before 1970 or past 2106 (uint32 seconds).
bool fits_ros1_time(Time t);

/// "none", "bz2", "lz4".
const char* compression_name(Compression compression);
/// From a chunk header's compression field; kUnsupported for anything else.
Result<Compression> parse_compression(const std::string& name);

/// Decompresses one chunk's data into `out`, which ends up exactly `size` bytes long. `out` is reused:
/// its memory is kept from call to call. Beyond what `out` holds, memory grows with the output actually
/// produced, so a lying `size` field costs nothing. kCorrupt/kTruncated when the data disagrees.
Status decompress_chunk(Compression compression, std::span<const uint8_t> data, uint32_t size,
                        std::vector<uint8_t>& out);
/// Compresses chunk data (bz2 as a bzip2 stream, lz4 as one LZ4 frame).
Result<std::vector<uint8_t>> compress_chunk(Compression compression, std::span<const uint8_t> data);

}  // namespace slict::io::ros1_detail
