#pragma once
// Loop-closure corrections as plain data, and how a receiver resolves them (ARCHITECTURE.md: corrections are
// asynchronous). The one vocabulary the odometry, the loop closer and the map server share.
//
// Frames. The odometry starts in frame 0 (epoch 0). Each time it applies a correction that shifts its window by
// G = T_new_old it starts the next epoch: frame e+1 is frame e moved by G, so T_first_{e+1} = T_first_e * G^-1
// (T_first_e: frame e expressed in frame 0; T_first_0 = identity). A keyframe names the frame it was made in
// (Keyframe::frame) and its pose in that frame. A loop closer works in frame 0 and, when it accepts a loop,
// sends a Correction: the new transform of the newest frame it has heard of into the world, and the corrected
// world poses of the keyframes it has. Every keyframe it does not list (made since, or not heard of) is moved
// with its frame:
//   T_world_body = T_world_first * T_first_{e_k} * T_{e_k}_body,  T_world_first = T_world_epoch * T_first_epoch^-1.
// Because a correction carries the whole state (every pose, the frame transform), a receiver only keeps the
// newest one (by `sequence`); keyframes and corrections may arrive in any order.
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/status.hpp"

namespace slict {

/// A keyframe's world pose (keyframe ids as the odometry gave them, Keyframe::id).
struct KeyframePose {
  uint64_t id = 0;
  Pose T_world_body;
};

/// The odometry frame a keyframe was made in.
struct OdometryFrame {
  uint32_t epoch = 0;   // 0 at start; +1 each time the odometry applied a correction that shifted its window
  Pose T_first_epoch;   // frame `epoch` expressed in frame 0 (the identity for epoch 0)
};

/// Ok when T_first_epoch is finite with a unit quaternion, and the identity for epoch 0.
Status validate(const OdometryFrame& frame);

/// Brings a pose in frame `frame.epoch` into frame 0: T_first_epoch * T_epoch_body. Epoch 0 returns the pose
/// unchanged (not multiplied by the identity), so that poses without any correction stay bit for bit.
Pose to_first_frame(const OdometryFrame& frame, const Pose& T_epoch_body);

/// What a loop closer sends when it accepts a loop.
struct Correction {
  uint32_t robot_id = 0;
  uint64_t sequence = 0;    // increases per producer; a receiver ignores one not newer than the last it applied
  uint32_t epoch = 0;       // the newest odometry frame among the keyframes the closer had
  Pose T_first_epoch;       // that frame in frame 0, as those keyframes said
  Pose T_world_epoch;       // that frame's new transform to the world
  std::vector<KeyframePose> poses;  // corrected world poses of every keyframe the closer has

  /// T_world_epoch * T_first_epoch^-1: what takes frame 0 to the world.
  Pose T_world_first() const;
};

/// Ok when every pose is finite with a unit quaternion (|q| within 1e-6 of 1), the ids are unique and epoch 0
/// has the identity T_first_epoch; otherwise the error names the first thing wrong.
Status validate(const Correction& correction);

/// Of corrections received together (waiting in a reader), the ones worth applying, as indices in arrival
/// order: per robot the one with the highest sequence (of equal ones the last). Each correction carries its
/// robot's whole state, so the others say nothing the chosen one does not; applying each in turn would move
/// the same keyframes once per correction.
std::vector<size_t> newest_per_robot(const std::vector<Correction>& batch);

/// What a receiver makes of the keyframes and corrections of one robot, in whatever order they arrive: the map
/// server's view, and the odometry's (odometry::OdometryEpochs). Pure data, no threads.
class CorrectionTracker {
 public:
  explicit CorrectionTracker(uint32_t robot_id = 0) : robot_id_(robot_id) {}

  /// A keyframe as the odometry made it: its frame and its pose in that frame. A non-finite pose, a
  /// non-identity frame 0 or an id added before is an error and changes nothing.
  Status add_keyframe(uint64_t id, const OdometryFrame& frame, const Pose& T_epoch_body);
  /// True when `correction` is now the current one; false when it is not newer (sequence) than the current
  /// one and is ignored. An invalid correction (validate()) or one of another robot is an error and changes
  /// nothing. Poses of keyframes not added yet are kept and used when they arrive.
  Result<bool> accept(const Correction& correction);

  /// The world pose of keyframe `id`: the current correction's pose when it lists the id; otherwise the
  /// keyframe's pose moved with its frame (header comment), or, with no correction yet, its pose in frame 0.
  /// Nothing for an id neither added nor listed.
  std::optional<Pose> world_pose(uint64_t id) const;
  /// The pose the odometry gave keyframe `id`, in frame 0 (nothing when not added).
  std::optional<Pose> first_frame_pose(uint64_t id) const;

  uint32_t robot_id() const { return robot_id_; }
  bool has_correction() const { return current_.has_value(); }
  /// The current correction (valid only when has_correction()).
  const Correction& correction() const { return *current_; }
  size_t keyframes() const { return keyframes_.size(); }

 private:
  struct Made {
    OdometryFrame frame;
    Pose T_epoch_body;
  };
  uint32_t robot_id_ = 0;
  std::unordered_map<uint64_t, Made> keyframes_;
  std::optional<Correction> current_;
  Pose T_world_first_;                          // of current_
  std::unordered_map<uint64_t, size_t> listed_;  // id -> index into current_->poses
};

}  // namespace slict
