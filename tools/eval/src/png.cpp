// PNG encoder (ISO/IEC 15948): signature, IHDR, one IDAT holding the zlib stream of filter-0 rows, IEND.
#include <zlib.h>

#include <array>
#include <string>

#include "slict/eval/plot.hpp"

namespace slict::eval {
namespace {

void put_u32_be(std::string& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out += static_cast<char>((v >> shift) & 0xffu);
}

/// Length, type, data, CRC-32 over type + data.
void put_chunk(std::string& out, const char type[4], const std::string& data) {
  put_u32_be(out, static_cast<uint32_t>(data.size()));
  const std::string body = std::string(type, 4) + data;
  out += body;
  const uLong crc = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(body.data()),
                          static_cast<uInt>(body.size()));
  put_u32_be(out, static_cast<uint32_t>(crc));
}

std::string filtered_rows(const Image& image) {
  const size_t row_bytes = 3 * static_cast<size_t>(image.width);
  std::string raw;
  raw.reserve((row_bytes + 1) * static_cast<size_t>(image.height));
  for (size_t y = 0; y < static_cast<size_t>(image.height); ++y) {
    raw += '\0';  // filter type 0 (None)
    raw.append(reinterpret_cast<const char*>(image.rgb.data() + y * row_bytes), row_bytes);
  }
  return raw;
}

Result<std::string> deflate(const std::string& raw) {
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::string out(size, '\0');
  const int rc = compress2(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(raw.data()),
                           static_cast<uLong>(raw.size()), 6);
  if (rc != Z_OK) return make_error(ErrorCode::kFailed, "zlib compress2 failed with code " + std::to_string(rc));
  out.resize(size);
  return out;
}

}  // namespace

Result<std::string> encode_png(const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != 3 * static_cast<size_t>(image.width) * static_cast<size_t>(image.height)) {
    return make_error(ErrorCode::kInvalidArgument, "png: image of " + std::to_string(image.width) + "x" +
                                                       std::to_string(image.height) + " has " +
                                                       std::to_string(image.rgb.size()) + " bytes of RGB");
  }
  SLICT_ASSIGN_OR_RETURN(const std::string idat, deflate(filtered_rows(image)));
  std::string ihdr;
  put_u32_be(ihdr, static_cast<uint32_t>(image.width));
  put_u32_be(ihdr, static_cast<uint32_t>(image.height));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // bit depth 8, colour type 2 (RGB), deflate, filter 0, no interlace
  std::string png("\x89PNG\r\n\x1a\n", 8);
  put_chunk(png, "IHDR", ihdr);
  put_chunk(png, "IDAT", idat);
  put_chunk(png, "IEND", "");
  return png;
}

}  // namespace slict::eval
