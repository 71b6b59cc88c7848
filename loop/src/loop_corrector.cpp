#include "slict/loop/loop_corrector.hpp"

#include <string>
#include <utility>

namespace slict::loop {

Result<LoopCorrector> LoopCorrector::create(const LoopOptions& options, uint32_t robot_id) {
  SLICT_ASSIGN_OR_RETURN(auto closer, LoopCloser::create(options));
  return LoopCorrector(std::move(closer), robot_id);
}

Result<LoopUpdate> LoopCorrector::add_keyframe(const Keyframe& keyframe) {
  const std::string what = "loop closure: keyframe " + std::to_string(keyframe.id);
  if (keyframe.robot_id != robot_id_) {
    return make_error(ErrorCode::kInvalidArgument, what + " is of robot " + std::to_string(keyframe.robot_id) +
                                                       ", this loop closer's is " + std::to_string(robot_id_));
  }
  if (keyframe.cloud_body == nullptr) return make_error(ErrorCode::kInvalidArgument, what + " has no cloud");
  const Status frame_ok = validate(keyframe.frame);
  if (!frame_ok.ok()) return frame_ok.error().wrap(what);
  // Always composed (T_first_0 is the identity): the closer sees what the lock-step closer saw before the
  // first shift, bit for bit (Pose's product renormalises the quaternion).
  const Pose T_first_body = keyframe.frame.T_first_epoch * keyframe.T_world_body;
  SLICT_ASSIGN_OR_RETURN(LoopResult result,
                         closer_.add_keyframe(keyframe.id, keyframe.stamp, T_first_body, *keyframe.cloud_body));
  if (keyframe.frame.epoch >= newest_.epoch) newest_ = keyframe.frame;
  LoopUpdate update;
  if (result.accepted) {
    ++sequence_;
    update.correction = make_correction();
  }
  update.result = std::move(result);
  return update;
}

Correction correction_of(const LoopCloser& closer, uint32_t chain, uint32_t robot_id, const OdometryFrame& newest,
                         uint64_t sequence) {
  Correction c;
  c.robot_id = robot_id;
  c.sequence = sequence;
  c.epoch = newest.epoch;
  c.T_first_epoch = newest.T_first_epoch;
  c.T_world_epoch = closer.T_world_odom(chain) * newest.T_first_epoch;
  for (const auto& [id, pose] : closer.poses(chain)) c.poses.push_back(KeyframePose{id, pose});
  return c;
}

Correction LoopCorrector::make_correction() const { return correction_of(closer_, 0, robot_id_, newest_, sequence_); }

}  // namespace slict::loop
