#include "slict/dds/keyframe_codec.hpp"

#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace slict::dds {
namespace {

constexpr uint32_t kStep = 24;

template <class T>
void put(uint8_t* dst, T v) {
  std::memcpy(dst, &v, sizeof(T));
}
template <class T>
T get(const uint8_t* src) {
  T v;
  std::memcpy(&v, src, sizeof(T));
  return v;
}

std::vector<msgs::PointFieldMsg> keyframe_fields() {
  using F = msgs::PointFieldMsg;
  return {F{"x", 0, F::kFloat32, 1},         F{"y", 4, F::kFloat32, 1}, F{"z", 8, F::kFloat32, 1},
          F{"intensity", 12, F::kFloat32, 1}, F{"t", 16, F::kInt32, 1},  F{"ring", 20, F::kUint16, 1}};
}

// Compressed form (before zstd): uint32 n, float32 q, then n int16 x, n int16 y, n int16 z, then n records of
// the plain layout's bytes 12..23 (intensity, t, ring, padding).
constexpr size_t kTail = kStep - 12;

std::vector<uint8_t> quantize(const std::vector<uint8_t>& plain, uint32_t n) {
  float max_abs = 0;
  for (uint32_t i = 0; i < n; ++i) {
    for (size_t a = 0; a < 3; ++a) max_abs = std::max(max_abs, std::abs(get<float>(&plain[i * kStep + 4 * a])));
  }
  const float q = std::max(0.001f, max_abs / 32767.0f);
  std::vector<uint8_t> raw(8 + size_t{n} * (6 + kTail));
  put<uint32_t>(raw.data(), n);
  put<float>(raw.data() + 4, q);
  for (uint32_t i = 0; i < n; ++i) {
    for (size_t a = 0; a < 3; ++a) {
      const float v = get<float>(&plain[i * kStep + 4 * a]) / q;
      const auto s = static_cast<int16_t>(std::clamp(std::lround(v), -32767L, 32767L));
      put<int16_t>(&raw[8 + (a * n + i) * 2], s);
    }
    std::memcpy(&raw[8 + size_t{n} * 6 + size_t{i} * kTail], &plain[i * kStep + 12], kTail);
  }
  std::vector<uint8_t> out(ZSTD_compressBound(raw.size()));
  const size_t z = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), 3);
  out.resize(ZSTD_isError(z) ? 0 : z);
  return out;
}

Result<std::vector<uint8_t>> dequantize(const uint8_t* data, size_t size, uint32_t points) {
  const size_t expected = 8 + size_t{points} * (6 + kTail);
  const unsigned long long content = ZSTD_getFrameContentSize(data, size);
  if (content == ZSTD_CONTENTSIZE_ERROR || content == ZSTD_CONTENTSIZE_UNKNOWN || content != expected) {
    return make_error(ErrorCode::kCorrupt, "keyframe: compressed cloud does not hold " + std::to_string(points) +
                                               " points (zstd frame size " + std::to_string(content) + ")");
  }
  // Checked before the buffer is made: a few bytes claiming a huge frame allocate nothing.
  if (content > kMaxZstdRatio * uint64_t{size}) {
    return make_error(ErrorCode::kCorrupt, "keyframe: " + std::to_string(size) + " compressed bytes cannot hold " +
                                               std::to_string(points) + " points (" + std::to_string(content) +
                                               " bytes): more than zstd's largest ratio, " +
                                               std::to_string(kMaxZstdRatio) + ":1");
  }
  std::vector<uint8_t> raw(expected);
  const size_t got = ZSTD_decompress(raw.data(), raw.size(), data, size);
  if (ZSTD_isError(got) || got != expected) {
    return make_error(ErrorCode::kCorrupt, std::string("keyframe: compressed cloud is damaged: ") +
                                               (ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short"));
  }
  if (get<uint32_t>(raw.data()) != points) {
    return make_error(ErrorCode::kCorrupt, "keyframe: compressed cloud's point count disagrees with width * height");
  }
  const float q = get<float>(raw.data() + 4);
  if (!(q > 0) || !std::isfinite(q)) return make_error(ErrorCode::kCorrupt, "keyframe: compressed cloud has a bad quantum");
  std::vector<uint8_t> plain(size_t{points} * kStep, 0);
  for (uint32_t i = 0; i < points; ++i) {
    for (size_t a = 0; a < 3; ++a) {
      const auto s = get<int16_t>(&raw[8 + (a * points + i) * 2]);
      put<float>(&plain[i * kStep + 4 * a], static_cast<float>(s) * q);
    }
    std::memcpy(&plain[i * kStep + 12], &raw[8 + size_t{points} * 6 + size_t{i} * kTail], kTail);
  }
  return plain;
}

/// The decoder options of the keyframe layout: times from "t" in ns relative to the header stamp, no
/// range limits (the odometry filtered the scan already).
LidarOptions keyframe_decode_options() {
  LidarOptions o;
  o.time_field = "t";
  o.time_unit = PointTimeUnit::kNanoseconds;
  o.time_reference = PointTimeReference::kRelative;
  o.missing_time = MissingPointTime::kError;
  o.min_range = 0.0;
  o.max_range = std::numeric_limits<double>::max();
  return o;
}

}  // namespace

msgs::PointCloud2Msg keyframe_cloud_msg(const PointCloud& cloud) {
  msgs::PointCloud2Msg m;
  m.header.stamp = cloud.stamp;
  m.header.frame_id = cloud.frame_id;
  m.height = 1;
  m.width = static_cast<uint32_t>(cloud.size());
  m.fields = keyframe_fields();
  m.point_step = kStep;
  m.row_step = kStep * m.width;
  m.is_dense = true;
  m.data.assign(size_t{m.row_step}, 0);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Point& p = cloud.points[i];
    uint8_t* d = &m.data[i * kStep];
    put<float>(d, p.x);
    put<float>(d + 4, p.y);
    put<float>(d + 8, p.z);
    put<float>(d + 12, p.intensity);
    put<int32_t>(d + 16, p.dt_ns);
    put<uint16_t>(d + 20, p.ring);
  }
  return m;
}

Result<std::unique_ptr<KeyframeView>> KeyframeView::create(const Keyframe& kf, const std::string& odom_frame,
                                                          KeyframeCloudEncoding encoding) {
  if (kf.cloud_body == nullptr) {
    return make_error(ErrorCode::kInvalidArgument, "keyframe " + std::to_string(kf.id) + " has no cloud");
  }
  std::unique_ptr<KeyframeView> v(new KeyframeView());
  v->odom_frame = odom_frame;
  v->cloud = keyframe_cloud_msg(*kf.cloud_body);
  v->cloud.header.stamp = kf.stamp;
  v->cloud.header.frame_id = "body";
  // The points' times count from the cloud stamp; the message counts them from the keyframe stamp.
  const int64_t shift = (kf.cloud_body->stamp - kf.stamp).ns();
  if (shift != 0) {
    for (size_t i = 0; i < kf.cloud_body->size(); ++i) {
      const int64_t t = kf.cloud_body->points[i].dt_ns + shift;
      if (t < std::numeric_limits<int32_t>::min() || t > std::numeric_limits<int32_t>::max()) {
        return make_error(ErrorCode::kInvalidArgument, "keyframe " + std::to_string(kf.id) +
                                                           ": a point time does not fit int32 ns of the keyframe stamp");
      }
      put<int32_t>(&v->cloud.data[i * kStep + 16], static_cast<int32_t>(t));
    }
  }
  if (encoding == KeyframeCloudEncoding::kQuantizedZstd) {
    v->cloud.data = quantize(v->cloud.data, v->cloud.width);
    if (v->cloud.data.empty() && v->cloud.width > 0) {
      return make_error(ErrorCode::kFailed, "keyframe " + std::to_string(kf.id) + ": zstd compression failed");
    }
  }
  v->cloud_view = std::make_unique<PointCloud2View>(v->cloud);
  KeyframeDds& m = v->msg;
  m.header.stamp = to_dds(kf.stamp);
  m.header.frame_id = const_cast<char*>(v->odom_frame.c_str());
  m.robot_id = kf.robot_id;
  m.keyframe_id = kf.id;
  m.frame.epoch = kf.frame.epoch;
  m.frame.t_first_epoch = to_dds(kf.frame.T_first_epoch);
  m.pose = to_dds(kf.T_world_body);
  m.cloud_encoding = static_cast<uint8_t>(encoding);
  m.cloud = v->cloud_view->msg();
  return v;
}

Result<DecodedKeyframe> from_dds(const KeyframeDds& m) {
  DecodedKeyframe out;
  Keyframe& kf = out.keyframe;
  const std::string what = "keyframe " + std::to_string(m.keyframe_id) + " of robot " + std::to_string(m.robot_id);
  kf.id = m.keyframe_id;
  kf.robot_id = m.robot_id;
  kf.stamp = from_dds(m.header.stamp);
  kf.frame.epoch = m.frame.epoch;
  SLICT_ASSIGN_OR_RETURN(kf.frame.T_first_epoch, from_dds(m.frame.t_first_epoch, what.c_str()));
  SLICT_ASSIGN_OR_RETURN(kf.T_world_body, from_dds(m.pose, what.c_str()));
  const msgs::PointCloud2Msg cloud = layout_of(m.cloud);
  std::span<const uint8_t> bytes = cloud_bytes(m.cloud);  // decoded where the sample holds them
  std::vector<uint8_t> dequantized;
  out.wire_bytes = bytes.size();
  const uint64_t points = uint64_t{cloud.width} * cloud.height;
  if (points > kMaxKeyframePoints) {
    return make_error(ErrorCode::kCorrupt, what + ": claims " + std::to_string(points) + " points (width " +
                                               std::to_string(cloud.width) + " x height " +
                                               std::to_string(cloud.height) + "), more than a keyframe may hold (" +
                                               std::to_string(kMaxKeyframePoints) + ", dds::kMaxKeyframePoints)");
  }
  if (m.cloud_encoding == static_cast<uint8_t>(KeyframeCloudEncoding::kQuantizedZstd)) {
    if (cloud.point_step != kStep) {
      return make_error(ErrorCode::kCorrupt, what + ": compressed cloud with point_step " +
                                                 std::to_string(cloud.point_step) + " (expected 24)");
    }
    SLICT_ASSIGN_OR_RETURN(dequantized, dequantize(bytes.data(), bytes.size(), static_cast<uint32_t>(points)));
    bytes = dequantized;
  } else if (m.cloud_encoding != static_cast<uint8_t>(KeyframeCloudEncoding::kPlain)) {
    return make_error(ErrorCode::kUnsupported,
                      what + ": unknown cloud_encoding " + std::to_string(int{m.cloud_encoding}) + " (0 plain, 1 compressed)");
  }
  auto decoded = msgs::decode_cloud(cloud, bytes, keyframe_decode_options());
  if (!decoded.ok()) return decoded.error().wrap(what);
  out.stats = decoded->stats;
  decoded->cloud.frame_id = "body";
  kf.cloud_body = std::make_shared<PointCloud>(std::move(decoded->cloud));
  return out;
}

}  // namespace slict::dds
