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
