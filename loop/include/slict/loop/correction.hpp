#pragma once
// What a loop correction changes, as plain data, and the seam through which it is applied to the surfel
// map(s) and the odometry (ARCHITECTURE.md: subtract each changed keyframe at its old pose, add it at
// the new one; shift the odometry's window and latest state so the next scans associate with the
// corrected map).
#include <cstdint>
#include <vector>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/status.hpp"

namespace slict::loop {

struct KeyframeCorrection {
  uint64_t id = 0;
  Pose T_world_body_before;
  Pose T_world_body_after;
};

struct Corrections {
  /// Every keyframe whose pose changed, in insertion order.
  std::vector<KeyframeCorrection> keyframes;
  /// Left-multiply the odometry's states (window and latest) by this to bring them into the corrected
  /// world: T_world_odom = T_world_latest_after * T_odom_latest^-1. Identity when nothing changed.
  Pose T_world_odom;

  bool empty() const { return keyframes.empty(); }
};

/// Receives corrections: a surfel map moves each keyframe (subtract at before, add at after); an
/// odometry shifts its states by T_world_odom (and then tells the LoopCloser, see
/// LoopCloser::acknowledge_odometry_shift).
class CorrectionSink {
 public:
  virtual ~CorrectionSink() = default;
  virtual Status apply(const Corrections& corrections) = 0;
};

}  // namespace slict::loop
