// libFuzzer target: slict_msgs/Keyframe and slict_msgs/Correction samples as the map server, the loop
// server and the odometry receive them over DDS: the CDR decoded the way a Cyclone reader does
// (cdr_sample.hpp), then dds::from_dds, which checks the poses, the cloud layout and either cloud encoding
// (plain, or quantised + zstd). What decodes must hold: a cloud of as many points as the message kept, all
// finite; a correction that passes validate() and whose poses are finite unit quaternions.
// Selector byte: bit 0 Correction (else Keyframe).
#include <cmath>

#include "fuzz_dds.hpp"
#include "slict/dds/cdr_sample.hpp"
#include "slict/dds/convert.hpp"
#include "slict/dds/keyframe_codec.hpp"

namespace {

using slict::fuzz::require;

bool finite_unit(const slict::Pose& T) {
  return T.p.allFinite() && T.q.coeffs().allFinite() && std::abs(T.q.norm() - 1.0) < 1e-6;
}

void check_keyframe(std::span<const uint8_t> cdr) {
  slict::dds::CdrSample<slict::dds::KeyframeDds> sample;
  if (!sample.decode(cdr).ok()) return;
  auto decoded = slict::dds::from_dds(sample.get());
  if (!decoded.ok()) return;
  const slict::Keyframe& kf = decoded->keyframe;
  require(kf.cloud_body != nullptr && finite_unit(kf.T_world_body) && finite_unit(kf.frame.T_first_epoch));
  require(decoded->stats.kept == kf.cloud_body->size());
  require(decoded->stats.input_points == uint64_t{sample.get().cloud.width} * sample.get().cloud.height);
  for (const slict::Point& p : kf.cloud_body->points) require(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
}

void check_correction(std::span<const uint8_t> cdr) {
  slict::dds::CdrSample<slict::dds::CorrectionDds> sample;
  if (!sample.decode(cdr).ok()) return;
  auto c = slict::dds::from_dds(sample.get());
  if (!c.ok()) return;
  require(slict::validate(*c).ok());
  require(c->poses.size() == sample.get().poses._length);
  require(finite_unit(c->T_world_epoch) && finite_unit(c->T_first_epoch));
  for (const auto& p : c->poses) require(finite_unit(p.T_world_body));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  slict::fuzz::DdsInput in;
  if (!slict::fuzz::split_input(data, size, in)) return 0;
  if (in.selector & 1) {
    check_correction(in.cdr);
  } else {
    check_keyframe(in.cdr);
  }
  return 0;
}
