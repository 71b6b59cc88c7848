// MCAP chunk compression with liblz4's frame API and libzstd.
#include "mcap_compression.hpp"

#include <lz4frame.h>
#include <zstd.h>

namespace slict::io::mcap {
namespace {

// The densest an LZ4 sequence gets is ~255 output bytes per input byte; a Zstandard RLE block turns
// 4 bytes into 128 KiB. Claims beyond these cannot be honest.
constexpr uint64_t kLz4MaxRatio = 256;
constexpr uint64_t kZstdMaxRatio = 32768;
constexpr uint64_t kSlackBytes = 1 << 16;
constexpr uint64_t kMaxChunkBytes = uint64_t{1} << 32;

Error size_error(const std::string& compression, size_t src, uint64_t claimed) {
  return make_error(ErrorCode::kCorrupt, "chunk (" + compression + ") of " + std::to_string(src) +
                                             " compressed bytes claims an impossible uncompressed size of " +
                                             std::to_string(claimed));
}

}  // namespace

struct ChunkDecompressor::Contexts {
  LZ4F_dctx* lz4 = nullptr;
  ZSTD_DCtx* zstd = nullptr;
};

ChunkDecompressor::ChunkDecompressor() : ctx_(std::make_unique<Contexts>()) {}

ChunkDecompressor::~ChunkDecompressor() {
  if (ctx_->lz4 != nullptr) LZ4F_freeDecompressionContext(ctx_->lz4);
  if (ctx_->zstd != nullptr) ZSTD_freeDCtx(ctx_->zstd);
}

Status ChunkDecompressor::decompress(const std::string& compression, std::span<const uint8_t> src,
                                     uint64_t uncompressed_size, std::vector<uint8_t>& dst) {
  uint64_t max_ratio = 0;
  if (compression.empty()) {
    max_ratio = 1;
  } else if (compression == "lz4") {
    max_ratio = kLz4MaxRatio;
  } else if (compression == "zstd") {
    max_ratio = kZstdMaxRatio;
  } else {
    return make_error(ErrorCode::kUnsupported, "chunk compression \"" + compression +
                                                   "\" (slict reads none, lz4 and zstd)");
  }
  const uint64_t reachable = static_cast<uint64_t>(src.size()) * max_ratio + kSlackBytes;
  if (compression.empty() ? uncompressed_size != src.size()
                          : (uncompressed_size > kMaxChunkBytes || uncompressed_size > reachable)) {
    return size_error(compression.empty() ? "none" : compression, src.size(), uncompressed_size);
  }
  dst.resize(static_cast<size_t>(uncompressed_size));
  if (compression.empty()) {
    std::copy(src.begin(), src.end(), dst.begin());
    return ok_status();
  }
  return compression == "lz4" ? lz4(src, dst) : zstd(src, dst);
}

Status ChunkDecompressor::lz4(std::span<const uint8_t> src, std::vector<uint8_t>& dst) {
  if (ctx_->lz4 == nullptr) {
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx_->lz4, LZ4F_VERSION))) {
      ctx_->lz4 = nullptr;
      return make_error(ErrorCode::kFailed, "cannot create an LZ4 decompression context");
    }
  }
  LZ4F_resetDecompressionContext(ctx_->lz4);
  size_t in_pos = 0;
  size_t out_pos = 0;
  size_t hint = 1;
  while (hint != 0) {
    size_t in_n = src.size() - in_pos;
    size_t out_n = dst.size() - out_pos;
    hint = LZ4F_decompress(ctx_->lz4, dst.data() + out_pos, &out_n, src.data() + in_pos, &in_n, nullptr);
    if (LZ4F_isError(hint)) {
      return make_error(ErrorCode::kCorrupt, std::string("lz4 chunk: ") + LZ4F_getErrorName(hint) +
                                                 " after " + std::to_string(in_pos) + " input bytes");
    }
    in_pos += in_n;
    out_pos += out_n;
    if (hint != 0 && in_n == 0 && out_n == 0) {
      return make_error(ErrorCode::kCorrupt, "lz4 chunk ends after " + std::to_string(in_pos) + " of " +
                                                 std::to_string(src.size()) + " bytes with " +
                                                 std::to_string(out_pos) + " of " + std::to_string(dst.size()) +
                                                 " bytes decoded (truncated frame or wrong uncompressed size)");
    }
  }
  if (out_pos != dst.size()) {
    return make_error(ErrorCode::kCorrupt, "lz4 chunk decodes to " + std::to_string(out_pos) +
                                               " bytes, its record says " + std::to_string(dst.size()));
  }
  return ok_status();
}

Status ChunkDecompressor::zstd(std::span<const uint8_t> src, std::vector<uint8_t>& dst) {
  if (ctx_->zstd == nullptr) ctx_->zstd = ZSTD_createDCtx();
  if (ctx_->zstd == nullptr) return make_error(ErrorCode::kFailed, "cannot create a zstd decompression context");
  const size_t n = ZSTD_decompressDCtx(ctx_->zstd, dst.data(), dst.size(), src.data(), src.size());
  if (ZSTD_isError(n)) {
    return make_error(ErrorCode::kCorrupt, std::string("zstd chunk: ") + ZSTD_getErrorName(n) + " (" +
                                               std::to_string(src.size()) + " bytes to " +
                                               std::to_string(dst.size()) + ")");
  }
  if (n != dst.size()) {
    return make_error(ErrorCode::kCorrupt, "zstd chunk decodes to " + std::to_string(n) + " bytes, its record says " +
                                               std::to_string(dst.size()));
  }
  return ok_status();
}

struct ChunkCompressor::Contexts {
  ZSTD_CCtx* zstd = nullptr;
};

ChunkCompressor::ChunkCompressor() : ctx_(std::make_unique<Contexts>()) {}

ChunkCompressor::~ChunkCompressor() {
  if (ctx_->zstd != nullptr) ZSTD_freeCCtx(ctx_->zstd);
}

Status ChunkCompressor::compress(const std::string& compression, std::span<const uint8_t> src,
                                 std::vector<uint8_t>& dst) {
  if (compression == "lz4") {
    LZ4F_preferences_t prefs = LZ4F_INIT_PREFERENCES;
    prefs.frameInfo.contentSize = src.size();
    dst.resize(LZ4F_compressFrameBound(src.size(), &prefs));
    const size_t n = LZ4F_compressFrame(dst.data(), dst.size(), src.data(), src.size(), &prefs);
    if (LZ4F_isError(n)) return make_error(ErrorCode::kFailed, std::string("lz4: ") + LZ4F_getErrorName(n));
    dst.resize(n);
    return ok_status();
  }
  if (compression == "zstd") {
    if (ctx_->zstd == nullptr) ctx_->zstd = ZSTD_createCCtx();
    if (ctx_->zstd == nullptr) return make_error(ErrorCode::kFailed, "cannot create a zstd compression context");
    dst.resize(ZSTD_compressBound(src.size()));
    const size_t n = ZSTD_compressCCtx(ctx_->zstd, dst.data(), dst.size(), src.data(), src.size(), ZSTD_CLEVEL_DEFAULT);
    if (ZSTD_isError(n)) return make_error(ErrorCode::kFailed, std::string("zstd: ") + ZSTD_getErrorName(n));
    dst.resize(n);
    return ok_status();
  }
  return make_error(ErrorCode::kUnsupported, "chunk compression \"" + compression + "\"");
}

}  // namespace slict::io::mcap
