#include "slict/remap/map_correction_sink.hpp"

#include <string>

namespace slict::remap {

Status MapCorrectionSink::apply(const loop::Corrections& corrections) {
  for (const loop::KeyframeCorrection& c : corrections.keyframes) {
    const Status s = map_.move_keyframe(c.id, c.T_world_body_after);
    if (!s.ok()) return s.error().wrap("moving keyframe " + std::to_string(c.id));
  }
  return ok_status();
}

}  // namespace slict::remap
