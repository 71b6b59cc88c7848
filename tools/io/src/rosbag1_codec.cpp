// Chunk compression of ROS 1 bags: bzip2 streams (libbz2) and LZ4 frames (liblz4's frame API, which
// reads what roslz4 writes). Decompression output is sized from the input (and what the reused output
// buffer already holds), grows only as data is actually produced, and never past the chunk header's
// `size`, so hostile size fields cannot force a large allocation.
#include <bzlib.h>
#include <lz4frame.h>

#include <algorithm>
#include <limits>
#include <memory>

#include "rosbag1_format.hpp"

namespace slict::io::ros1_detail {
namespace {

constexpr size_t kMinOutputStep = 64 * 1024;

/// Output space for a decompressor: grows `out` (never shrinking what it already holds) so that
/// `capacity` bytes are usable, `capacity` never passing the chunk's `size`.
class Output {
 public:
  /// Starts with min(size, initial) usable bytes, or more if `out` already holds them.
  Output(std::vector<uint8_t>& out, size_t size, size_t initial) : out_(out), size_(size) {
    capacity_ = std::min(size, std::max(initial, out.size()));
    if (out_.size() < capacity_) out_.resize(capacity_);
  }
  uint8_t* at(size_t offset) { return out_.data() + offset; }
  size_t capacity() const { return capacity_; }
  bool at_limit() const { return capacity_ == size_; }
  /// Doubles the usable bytes (at least kMinOutputStep more), up to `size`; copies what was produced.
  void grow() {
    capacity_ = std::min(size_, std::max(capacity_ * 2, capacity_ + kMinOutputStep));
    if (out_.size() < capacity_) out_.resize(capacity_);
  }
  void finish(size_t produced) { out_.resize(produced); }

 private:
  std::vector<uint8_t>& out_;
  size_t size_;
  size_t capacity_ = 0;
};

Error too_much(const char* codec, size_t size) {
  return make_error(ErrorCode::kCorrupt,
                    std::string(codec) + " chunk data decompresses to more than its header's size " + std::to_string(size));
}

Error size_mismatch(const char* codec, size_t produced, size_t size) {
  return make_error(ErrorCode::kCorrupt, std::string(codec) + " chunk data decompresses to " + std::to_string(produced) +
                                             " bytes, its header says " + std::to_string(size));
}

struct Bz2Stream {
  bz_stream s{};
  bool initialised = false;
  ~Bz2Stream() {
    if (initialised) BZ2_bzDecompressEnd(&s);
  }
};

/// With the output full, a 1-byte probe tells a stream that ends here from one that has more.
Status bz2_expect_end(bz_stream& s, size_t size) {
  char probe = 0;
  s.next_out = &probe;
  s.avail_out = 1;
  const int rc = BZ2_bzDecompress(&s);
  if (rc == BZ_STREAM_END && s.avail_out == 1) return ok_status();
  if (rc != BZ_OK && rc != BZ_STREAM_END) {
    return make_error(ErrorCode::kCorrupt, "bz2 chunk data is corrupt (bzlib error " + std::to_string(rc) + ")");
  }
  if (s.avail_out == 1 && s.avail_in == 0) {
    return make_error(ErrorCode::kTruncated, "bz2 chunk data ends before its stream does");
  }
  return too_much("bz2", size);
}

/// bzip2 rarely compresses point data more than ~10x; past that the output grows as it is produced.
constexpr size_t kBz2InitialRatio = 16;

Status decompress_bz2(std::span<const uint8_t> data, uint32_t size, std::vector<uint8_t>& out) {
  Bz2Stream stream;
  if (BZ2_bzDecompressInit(&stream.s, 0, 0) != BZ_OK) return make_error(ErrorCode::kFailed, "bz2: cannot initialise");
  stream.initialised = true;
  if (data.size() > std::numeric_limits<unsigned>::max()) return make_error(ErrorCode::kUnsupported, "bz2 chunk over 4 GiB");
  // bzlib takes non-const pointers but does not write through next_in.
  stream.s.next_in = const_cast<char*>(reinterpret_cast<const char*>(data.data()));
  stream.s.avail_in = static_cast<unsigned>(data.size());
  Output output(out, size, data.size() * kBz2InitialRatio + kMinOutputStep);
  size_t produced = 0;
  while (true) {
    if (produced == output.capacity()) {
      if (output.at_limit()) {
        SLICT_RETURN_IF_ERROR(bz2_expect_end(stream.s, size));
        break;
      }
      output.grow();
    }
    const size_t room = std::min<size_t>(output.capacity() - produced, std::numeric_limits<unsigned>::max());
    stream.s.next_out = reinterpret_cast<char*>(output.at(produced));
    stream.s.avail_out = static_cast<unsigned>(room);
    const int rc = BZ2_bzDecompress(&stream.s);
    produced += room - stream.s.avail_out;
    if (rc == BZ_STREAM_END) break;
    if (rc != BZ_OK) {
      return make_error(ErrorCode::kCorrupt, "bz2 chunk data is corrupt (bzlib error " + std::to_string(rc) + ")");
    }
    if (stream.s.avail_in == 0 && stream.s.avail_out != 0) {
      return make_error(ErrorCode::kTruncated, "bz2 chunk data ends before its stream does");
    }
  }
  if (produced != size) return size_mismatch("bz2", produced, size);
  output.finish(produced);
  return ok_status();
}

struct Lz4Context {
  LZ4F_dctx* ctx = nullptr;
  ~Lz4Context() { LZ4F_freeDecompressionContext(ctx); }
};

/// LZ4 expands at most ~255x, so its output is sized from the input once.
constexpr size_t kLz4MaxRatio = 255;

Status decompress_lz4(std::span<const uint8_t> data, uint32_t size, std::vector<uint8_t>& out) {
  Lz4Context context;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&context.ctx, LZ4F_VERSION))) {
    return make_error(ErrorCode::kFailed, "lz4: cannot create a decompression context");
  }
  Output output(out, size, data.size() * kLz4MaxRatio + kMinOutputStep);
  size_t produced = 0;
  size_t consumed = 0;
  while (true) {
    if (produced == output.capacity() && !output.at_limit()) output.grow();
    // With the output full, a 1-byte probe shows whether the frame has more to give.
    uint8_t probe = 0;
    const bool full = produced == output.capacity();
    size_t dst_size = full ? 1 : output.capacity() - produced;
    size_t src_size = data.size() - consumed;
    const size_t hint = LZ4F_decompress(context.ctx, full ? &probe : output.at(produced), &dst_size,
                                        data.data() + consumed, &src_size, nullptr);
    if (LZ4F_isError(hint)) {
      return make_error(ErrorCode::kCorrupt, std::string("lz4 chunk data is corrupt: ") + LZ4F_getErrorName(hint));
    }
    if (full && dst_size > 0) return too_much("lz4", size);
    produced += full ? 0 : dst_size;
    consumed += src_size;
    if (hint == 0) break;  // frame complete
    if (src_size == 0 && dst_size == 0) {  // no progress: the input is used up (or refused)
      if (consumed == data.size()) return make_error(ErrorCode::kTruncated, "lz4 chunk data ends before its frame does");
      return make_error(ErrorCode::kCorrupt, "lz4 chunk data: decoder stopped at byte " + std::to_string(consumed));
    }
  }
  if (consumed != data.size()) {
    return make_error(ErrorCode::kCorrupt, "lz4 chunk data has " + std::to_string(data.size() - consumed) +
                                               " bytes after its frame");
  }
  if (produced != size) return size_mismatch("lz4", produced, size);
  output.finish(produced);
  return ok_status();
}

Result<std::vector<uint8_t>> compress_bz2(std::span<const uint8_t> data) {
  if (data.size() > std::numeric_limits<unsigned>::max() / 2) {
    return make_error(ErrorCode::kInvalidArgument, "bz2: chunk over 2 GiB");
  }
  // bzip2's documented bound: 1% larger plus 600 bytes.
  std::vector<uint8_t> out(data.size() + data.size() / 100 + 600);
  auto out_len = static_cast<unsigned>(out.size());
  const int rc = BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(out.data()), &out_len,
                                          const_cast<char*>(reinterpret_cast<const char*>(data.data())),
                                          static_cast<unsigned>(data.size()), 9, 0, 30);
  if (rc != BZ_OK) return make_error(ErrorCode::kFailed, "bz2: compression failed (bzlib error " + std::to_string(rc) + ")");
  out.resize(out_len);
  return out;
}

Result<std::vector<uint8_t>> compress_lz4(std::span<const uint8_t> data) {
  // The frame options roslz4 writes, and the only ones its decoder (python3-rosbag's) accepts:
  // independent 1 MiB blocks, no block checksums, no content size, a content checksum.
  LZ4F_preferences_t prefs{};
  prefs.frameInfo.blockSizeID = LZ4F_max1MB;
  prefs.frameInfo.blockMode = LZ4F_blockIndependent;
  prefs.frameInfo.contentChecksumFlag = LZ4F_contentChecksumEnabled;
  std::vector<uint8_t> out(LZ4F_compressFrameBound(data.size(), &prefs));
  const size_t n = LZ4F_compressFrame(out.data(), out.size(), data.data(), data.size(), &prefs);
  if (LZ4F_isError(n)) return make_error(ErrorCode::kFailed, std::string("lz4: ") + LZ4F_getErrorName(n));
  out.resize(n);
  return out;
}

}  // namespace

Status decompress_chunk(Compression compression, std::span<const uint8_t> data, uint32_t size,
                        std::vector<uint8_t>& out) {
  switch (compression) {
    case Compression::kNone:
      if (data.size() != size) return size_mismatch("uncompressed", data.size(), size);
      out.assign(data.begin(), data.end());
      return ok_status();
    case Compression::kBz2:
    case Compression::kLz4:
      if (size == 0 && data.empty()) {  // rosbag's placeholder for a chunk it had not finished
        out.clear();
        return ok_status();
      }
      return compression == Compression::kBz2 ? decompress_bz2(data, size, out) : decompress_lz4(data, size, out);
    case Compression::kZstd: break;
  }
  return make_error(ErrorCode::kUnsupported, "ROS 1 bag chunks are none, bz2 or lz4");
}

Result<std::vector<uint8_t>> compress_chunk(Compression compression, std::span<const uint8_t> data) {
  switch (compression) {
    case Compression::kNone: return std::vector<uint8_t>(data.begin(), data.end());
    case Compression::kBz2: return compress_bz2(data);
    case Compression::kLz4: return compress_lz4(data);
    case Compression::kZstd: break;
  }
  return make_error(ErrorCode::kUnsupported, "ROS 1 bag chunks are none, bz2 or lz4");
}

}  // namespace slict::io::ros1_detail
