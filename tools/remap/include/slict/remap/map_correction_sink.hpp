#pragma once
// Applies loop-closure corrections to a surfel map (ARCHITECTURE.md: re-mapping): each changed keyframe
// is subtracted at its old pose and added at its new one (SurfelMap::move_keyframe, eq. 4-5).
#include "slict/loop/correction.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace slict::remap {

class MapCorrectionSink final : public loop::CorrectionSink {
 public:
  explicit MapCorrectionSink(mapping::SurfelMap& map) : map_(map) {}
  /// Moves every keyframe of `corrections` (T_world_odom is the odometry's business); stops at the first
  /// keyframe the map refuses, naming it.
  Status apply(const loop::Corrections& corrections) override;

 private:
  mapping::SurfelMap& map_;
};

}  // namespace slict::remap
