#pragma once
// The loop closer as slict_offline and the loop server run it (interfaces/correction.hpp): keyframes arrive
// tagged with the odometry frame they were made in, in any epoch; each is brought into frame 0,
// T_first_body = T_first_epoch * T_epoch_body, and the LoopCloser works in frame 0 throughout (its odom frame
// is frame 0, so it is never told of the odometry's shifts). When it accepts a loop it says so as a
// Correction: the newest frame it has heard of, that frame's transform to the world
// T_world_epoch = T_world_odom * T_first_epoch, and every keyframe's pose-graph pose.
//
// This is what the lock-step use (a closer in the odometry's current frame, told of every window shift G by
// T_world_odom <- T_world_odom G^-1) computes: with T_first_e the composition of the shifts, that closer's
// T_world_odom is this one's T_world_odom * T_first_e, so every new keyframe enters at the same world pose
// T_world_odom T_first_e T_e_body, and the odometry edges (relative poses of consecutive keyframes) are the
// same; the two differ only in rounding.
#include <cstdint>
#include <optional>
#include <utility>

#include "slict/interfaces/correction.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/loop/loop_closer.hpp"
#include "slict/loop/options.hpp"

namespace slict::loop {

struct LoopUpdate {
  LoopResult result;                     // the search, the registrations and the pose-graph solve
  std::optional<Correction> correction;  // when a loop was accepted
};

/// The Correction numbered `sequence` for robot `robot_id` whose keyframes are the chain `chain` of `closer`:
/// the newest frame `newest`, its transform to the world T_world_odom(chain) * T_first_epoch, and every keyframe's
/// pose-graph pose.
Correction correction_of(const LoopCloser& closer, uint32_t chain, uint32_t robot_id, const OdometryFrame& newest,
                         uint64_t sequence);

class LoopCorrector {
 public:
  /// Fails when the options are invalid (naming the key).
  static Result<LoopCorrector> create(const LoopOptions& options, uint32_t robot_id = 0);

  /// A keyframe as the odometry emitted it (T_world_body in frame keyframe.frame, a deskewed body-frame cloud):
  /// runs the loop search on it. A keyframe of another robot, without a cloud or with a bad frame is an error.
  Result<LoopUpdate> add_keyframe(const Keyframe& keyframe);

  uint32_t robot_id() const { return robot_id_; }
  /// The newest odometry frame among the keyframes added.
  const OdometryFrame& newest_frame() const { return newest_; }
  const LoopCloser& closer() const { return closer_; }

 private:
  LoopCorrector(LoopCloser closer, uint32_t robot_id) : closer_(std::move(closer)), robot_id_(robot_id) {}
  /// The closer's state as the Correction numbered sequence_.
  Correction make_correction() const;

  LoopCloser closer_;
  uint32_t robot_id_ = 0;
  OdometryFrame newest_;
  uint64_t sequence_ = 0;  // of the last correction made
};

}  // namespace slict::loop
