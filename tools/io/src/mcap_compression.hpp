#pragma once
// Private to slict_io: MCAP chunk compression, "" (none), "lz4" (an LZ4 frame) and "zstd" (a Zstandard
// frame). The contexts are kept between chunks.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "slict/interfaces/status.hpp"

namespace slict::io::mcap {

class ChunkDecompressor {
 public:
  ChunkDecompressor();
  ~ChunkDecompressor();
  ChunkDecompressor(const ChunkDecompressor&) = delete;
  ChunkDecompressor& operator=(const ChunkDecompressor&) = delete;

  /// Decompresses `src` into `dst` (resized to `uncompressed_size`); the result must be exactly that long.
  /// Sizes no real compressor could reach from `src` are refused before anything is allocated.
  Status decompress(const std::string& compression, std::span<const uint8_t> src, uint64_t uncompressed_size,
                    std::vector<uint8_t>& dst);

 private:
  Status lz4(std::span<const uint8_t> src, std::vector<uint8_t>& dst);
  Status zstd(std::span<const uint8_t> src, std::vector<uint8_t>& dst);
  struct Contexts;
  std::unique_ptr<Contexts> ctx_;
};

class ChunkCompressor {
 public:
  ChunkCompressor();
  ~ChunkCompressor();
  ChunkCompressor(const ChunkCompressor&) = delete;
  ChunkCompressor& operator=(const ChunkCompressor&) = delete;

  /// `compression` is "lz4" or "zstd"; the frame goes to `dst` (replacing its content).
  Status compress(const std::string& compression, std::span<const uint8_t> src, std::vector<uint8_t>& dst);

 private:
  struct Contexts;
  std::unique_ptr<Contexts> ctx_;
};

}  // namespace slict::io::mcap
