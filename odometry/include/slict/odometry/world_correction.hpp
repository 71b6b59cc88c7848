#pragma once
// Loop-closure corrections as the estimator takes them: keyframes with new world poses (slict::KeyframePose,
// interfaces/correction.hpp; OdometryEpochs in odometry_epochs.hpp resolves a slict::Correction into them).
// The estimator moves those keyframes in its surfel map (subtract at the old pose, add at the new one) and
// moves its window by one rigid change of world G = T_new_old, the correction of the newest corrected
// keyframe, so that the next scans associate with the corrected map.
//
// Under G = (R_g, t_g) a state becomes (G T_world_body, R_g v_world, the same biases). The
// marginalisation prior r = r0 + J dx, dx = x [-] x0 per block (factors.hpp's PoseManifold: position
// p - p0 in the world frame, rotation Log(q0^-1 q) in the body frame; speed_bias v - v0, b - b0) is
// rewritten so that it takes at G(x) the value it took at x:
//   p' - p0' = R_g (p - p0),  Log(q0'^-1 q') = Log(q0^-1 q),  v' - v0' = R_g (v - v0),
// hence x0' = G(x0), r0' = r0, and the columns of J multiplying a position or a velocity are
// right-multiplied by R_g^T (rotation and bias columns are unchanged). This is exact for any G. The
// factors that were marginalised into the prior are invariant under G only when G keeps gravity
// (g_world = (0, 0, -g)): a rotation about world z and a translation. A tilted G would leave IMU
// factors and prior disagreeing about "down", so the default shift keeps only the yaw of the
// correction (WindowShift::kYawTranslation) and the translation that puts the reference keyframe's
// position exactly where the correction says.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "slict/interfaces/correction.hpp"
#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/mapping/surfel_map.hpp"
#include "slict/odometry/marginalization.hpp"
#include "slict/odometry/state.hpp"

namespace slict::odometry {

enum class WindowShift {
  kYawTranslation,  // rotation about world z (the twist of the correction) and translation: keeps gravity
  kFull,            // the whole correction of the reference keyframe (tilts the world against gravity)
};

struct CorrectionOptions {
  WindowShift shift = WindowShift::kYawTranslation;
  /// A keyframe whose pose changes by less than both bounds keeps its old pose (in the map and in the
  /// keyframe list): a pose graph re-solve nudges every keyframe, and moving a keyframe costs ~0.7 us per
  /// point. The change is not lost: the next correction compares with the pose the keyframe still has.
  double min_translation = 0;   // m
  double min_rotation_deg = 0;  // deg
};

struct CorrectionOutcome {
  size_t keyframes_moved = 0;      // given their new pose (and moved in the map, those in it)
  size_t keyframes_unchanged = 0;  // listed, but within CorrectionOptions' bounds
  std::optional<uint64_t> reference_id;  // the newest moved keyframe, whose correction moved the window
  Pose T_new_old;                  // the rigid transform applied to the window and the prior
  double max_translation = 0;      // m, the largest keyframe correction (position change)
  double max_rotation_deg = 0;     // deg, the largest keyframe rotation change
  double map_update_seconds = 0;   // moving the keyframes in the surfel map
  double shift_seconds = 0;        // moving the window states and the prior
};

/// The world change that takes T_world_body_old to T_world_body_new: the whole T_new T_old^-1
/// (kFull), or its rotation about world z (swing-twist: the twist about z) with the translation that
/// maps the old position onto the new one (kYawTranslation).
Pose world_shift(const Pose& T_world_body_old, const Pose& T_world_body_new, WindowShift shift);

/// The state under the world change G = T_new_old: pose G T, velocity R_g v, biases and stamp kept.
NavState shifted_state(const NavState& x, const Pose& T_new_old);

/// Moves every listed keyframe whose pose changed beyond the options' bounds, in `map` (subtract at the old
/// pose, add at the new one: SurfelMap::move_keyframe) and in `keyframes` (matched by Keyframe::id). Fills
/// the keyframe counts, reference_id, the largest changes and map_update_seconds of `outcome`, and the
/// reference keyframe's old and new pose. An unknown or repeated id, a non-finite pose, or a keyframe
/// the map refuses is an error, and then neither the map nor the list has changed.
Status move_keyframes(const std::vector<KeyframePose>& poses, const CorrectionOptions& options,
                      mapping::SurfelMap& map, std::vector<Keyframe>& keyframes, CorrectionOutcome& outcome,
                      Pose& reference_before, Pose& reference_after);

/// Rewrites `prior` for the world change G = T_new_old (see the header comment). Its blocks must be the
/// estimator's: kPose blocks (PoseManifold poses), 9-wide Euclidean speed_bias blocks (v_world, b_g,
/// b_a) and 2-wide gravity tilt blocks (factors.hpp); any other block is an error and leaves the prior
/// unchanged. The live parameter blocks are not touched: the caller shifts its states (shift_tilt).
Status shift_prior(Prior& prior, const Pose& T_new_old);
/// Gravity's tilt (factors.hpp gravity_from_tilt) after the world change: exact for a change about z (the
/// default WindowShift), to first order in the tilt of G otherwise.
void shift_tilt(double* tilt, const Pose& T_new_old);

}  // namespace slict::odometry
