#pragma once
// The odometry frames (epochs) of one estimator and the corrections it took (interfaces/correction.hpp):
// what slict_offline and the odometry component both run beside the Estimator.
//
// - As the estimator's KeyframeSink it tags every keyframe with the robot id and the current frame (its pose
//   stays the estimator's, in that frame), records it, and forwards it (to a loop closer, a publisher).
// - apply() resolves a Correction into a world pose for every keyframe of the estimator (CorrectionTracker:
//   the listed pose, or the keyframe moved with its frame when the correction does not list it because it
//   was made after the loop closer's newest keyframe), and hands them to Estimator::apply_keyframe_corrections
//   (all or nothing). When that shifted the window by G = T_new_old the next epoch starts:
//   T_first_{e+1} = T_first_e * G^-1. A correction delivered late is thus applied to every keyframe made
//   since; the approximation against delivering it at once is that those keyframes move rigidly with their
//   frame instead of being re-solved in the pose graph, and (with WindowShift::kYawTranslation) that the
//   window's shift pivots about the newest keyframe rather than the loop closer's newest one.
// - The final trajectory: each final state is brought into frame 0 (undoing the shifts before it: the
//   uncorrected trajectory), then corrected by the keyframe corrections C_k = T_world_k * T_first_k^-1
//   (T_world_k the current world pose of keyframe k, T_first_k its pose as made, in frame 0): a state at time
//   t between keyframes k and k+1 takes C = interpolate(C_k, C_k+1, s), s = (t - t_k) / (t_k+1 - t_k)
//   (geodesic rotation, linear translation, lie::interpolate), and becomes C * T. States before the first
//   keyframe take C_0, after the last C_last; a keyframe's own state becomes its corrected pose. Without any
//   correction both trajectories are the states as the estimator gave them.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "slict/interfaces/correction.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/odometry/estimator.hpp"
#include "slict/odometry/state.hpp"
#include "slict/odometry/world_correction.hpp"

namespace slict::odometry {

class OdometryEpochs final : public KeyframeSink {
 public:
  explicit OdometryEpochs(uint32_t robot_id = 0, const CorrectionOptions& options = {});

  /// Where tagged keyframes go next (not owned; may be null).
  void set_downstream(KeyframeSink* sink) { downstream_ = sink; }
  /// Tags the keyframe (robot_id, frame()), records it and forwards the tagged copy. A keyframe the tracker
  /// refuses (a repeated id, a non-finite pose) is still forwarded; the first such error is kept in status().
  void on_keyframe(const Keyframe& keyframe) override;

  /// Applies `correction` to `estimator`, between two Estimator::process() calls. Nothing (and no change) when
  /// it is not newer than the last one applied. An invalid correction, an estimator keyframe that was not
  /// given to on_keyframe(), status() not ok, or an error of Estimator::apply_keyframe_corrections changes
  /// nothing and is returned.
  Result<std::optional<CorrectionOutcome>> apply(const Correction& correction, Estimator& estimator);

  uint32_t robot_id() const { return tracker_.robot_id(); }
  /// The frame the estimator's states are in now.
  const OdometryFrame& frame() const { return frame_; }
  /// Keyframes as made and the last correction applied: the world pose of every keyframe.
  const CorrectionTracker& tracker() const { return tracker_; }
  /// The first keyframe the tracker refused, if any.
  const Status& status() const { return status_; }
  /// The epoch of final state `index` (Estimator::final_states()).
  uint32_t state_epoch(size_t index) const;

  /// The final states in frame 0 (stamps strictly increasing: a state not after the previous one is left out).
  std::vector<StampedPose> uncorrected_trajectory(const std::vector<NavState>& final_states) const;
  /// The final states corrected as the header comment says.
  std::vector<StampedPose> corrected_trajectory(const std::vector<NavState>& final_states) const;
  /// `keyframes` (the estimator's) with their world poses (tracker().world_pose; unchanged when unknown).
  std::vector<Keyframe> corrected_keyframes(const std::vector<Keyframe>& keyframes) const;

 private:
  struct Made {
    uint64_t id = 0;
    Time stamp;
  };
  /// Frame e in frame 0 (T_first_e), and the index of its first final state.
  struct Epoch {
    Pose T_first_epoch;
    size_t first_state = 0;
  };

  CorrectionOptions options_;
  KeyframeSink* downstream_ = nullptr;
  OdometryFrame frame_;
  std::vector<Epoch> epochs_{Epoch{}};
  std::vector<Made> made_;  // in the order made
  CorrectionTracker tracker_;
  Status status_;
};

}  // namespace slict::odometry
