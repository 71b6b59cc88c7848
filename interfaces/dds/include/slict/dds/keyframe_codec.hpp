#pragma once
// Keyframes on the wire (slict_msgs/Keyframe): the pose, the odometry frame it was made in, and the
// deskewed body-frame cloud as a PointCloud2 with fields
//   x y z float32 @0/4/8, intensity float32 @12, t int32 @16 (ns from the header stamp), ring uint16 @20,
//   point_step 24,
// decoded by the same msgs::decode_cloud the bag readers use. cloud_encoding 1 (optional) sends the same
// layout compressed: coordinates quantised to int16 steps of q = max(1 mm, max |coordinate| / 32767)
// (error at most q/2 per axis, plus float32 rounding), the other fields as they are, all through zstd; cloud.fields still name
// the decoded layout and cloud.data holds the compressed bytes.
#include <memory>
#include <string>

#include "slict/dds/convert.hpp"
#include "slict/dds/types.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace slict::dds {

enum class KeyframeCloudEncoding : uint8_t { kPlain = 0, kQuantizedZstd = 1 };

/// The most points a received keyframe may hold (width x height), in either encoding: 2^21 = 2097152, eight
/// times a 128-beam lidar's 2048 x 128 scan. Decoded, that is 50 MB in the plain layout (38 MB before the
/// dequantisation); a keyframe claiming more is refused before anything is allocated for it.
inline constexpr uint64_t kMaxKeyframePoints = uint64_t{1} << 21;

/// The most bytes a zstd frame can decompress to per byte of it: a block regenerates at most 128 KiB
/// (Block_Maximum_Size, RFC 8878 3.1.1.2.3) and takes at least 4 bytes (a 3-byte block header and the one
/// byte an RLE block repeats), so no frame exceeds 131072 / 4 = 32768:1, whatever level or encoder made it.
/// The quantised layout comes within 3 % of it: a cloud of points at the origin (zero intensity, time and
/// ring) is zero bytes but for its 8-byte head, and slict's encoder (zstd level 3) makes 2^21 of them,
/// 37748744 bytes, into 1182 (31936:1; levels 1 to 22 gave 1181 or 1182 bytes, measured with libzstd 1.5.4;
/// test_cdr_sample checks it). A compressed keyframe whose frame claims more than this times its size is
/// refused before its buffer is allocated.
inline constexpr uint64_t kMaxZstdRatio = 131072 / 4;

struct KeyframeView {
  static Result<std::unique_ptr<KeyframeView>> create(const Keyframe& keyframe, const std::string& odom_frame,
                                                      KeyframeCloudEncoding encoding = KeyframeCloudEncoding::kPlain);
  KeyframeView(const KeyframeView&) = delete;
  KeyframeView& operator=(const KeyframeView&) = delete;

  msgs::PointCloud2Msg cloud;
  std::unique_ptr<PointCloud2View> cloud_view;
  std::string odom_frame;
  KeyframeDds msg{};

 private:
  KeyframeView() = default;
};

/// The body-frame cloud of keyframe `keyframe` in the layout above (the plain encoding).
msgs::PointCloud2Msg keyframe_cloud_msg(const PointCloud& cloud_body);

struct DecodedKeyframe {
  Keyframe keyframe;
  msgs::CloudDecodeStats stats;
  size_t wire_bytes = 0;  // cloud.data as received
};
/// Checks and decodes a keyframe message: a bad pose, an unknown encoding, a cloud whose fields do not fit
/// its point_step, or compressed data that does not decompress to what it claims are errors naming it.
Result<DecodedKeyframe> from_dds(const KeyframeDds& msg);

}  // namespace slict::dds
