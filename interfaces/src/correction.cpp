#include "slict/interfaces/correction.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_set>

namespace slict {
namespace {

constexpr double kUnitTolerance = 1e-6;    // |q| - 1
constexpr double kIdentityTolerance = 1e-9;  // T_first_0 against the identity (m, and quaternion components)

/// Empty when `T` is a finite rigid pose; otherwise what is wrong with it.
std::string pose_problem(const Pose& T) {
  if (!T.q.coeffs().allFinite() || !T.p.allFinite()) return "is not finite";
  if (std::abs(T.q.norm() - 1.0) > kUnitTolerance) return "has a non-unit quaternion (|q| = " + std::to_string(T.q.norm()) + ")";
  return {};
}

bool is_identity(const Pose& T) {
  return T.p.norm() <= kIdentityTolerance && (T.q.coeffs() - Eigen::Quaterniond::Identity().coeffs()).norm() <= kIdentityTolerance;
}

std::string frame_problem(const OdometryFrame& frame) {
  if (std::string p = pose_problem(frame.T_first_epoch); !p.empty()) return "T_first_epoch " + p;
  if (frame.epoch == 0 && !is_identity(frame.T_first_epoch)) return "T_first_epoch of epoch 0 is not the identity";
  return {};
}

}  // namespace

Status validate(const OdometryFrame& frame) {
  if (std::string p = frame_problem(frame); !p.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "odometry frame " + std::to_string(frame.epoch) + ": " + p);
  }
  return ok_status();
}

Pose to_first_frame(const OdometryFrame& frame, const Pose& T_epoch_body) {
  if (frame.epoch == 0) return T_epoch_body;
  return frame.T_first_epoch * T_epoch_body;
}

Pose Correction::T_world_first() const { return T_world_epoch * T_first_epoch.inverse(); }

Status validate(const Correction& c) {
  const std::string what = "correction " + std::to_string(c.sequence) + " of robot " + std::to_string(c.robot_id) + ": ";
  if (std::string p = frame_problem(OdometryFrame{c.epoch, c.T_first_epoch}); !p.empty()) {
    return make_error(ErrorCode::kInvalidArgument, what + p);
  }
  if (std::string p = pose_problem(c.T_world_epoch); !p.empty()) {
    return make_error(ErrorCode::kInvalidArgument, what + "T_world_epoch " + p);
  }
  std::unordered_set<uint64_t> ids;
  for (const KeyframePose& kp : c.poses) {
    if (std::string p = pose_problem(kp.T_world_body); !p.empty()) {
      return make_error(ErrorCode::kInvalidArgument, what + "pose of keyframe " + std::to_string(kp.id) + " " + p);
    }
    if (!ids.insert(kp.id).second) {
      return make_error(ErrorCode::kInvalidArgument, what + "keyframe " + std::to_string(kp.id) + " is listed twice");
    }
  }
  return ok_status();
}

Status CorrectionTracker::add_keyframe(uint64_t id, const OdometryFrame& frame, const Pose& T_epoch_body) {
  const std::string what = "keyframe " + std::to_string(id) + " of robot " + std::to_string(robot_id_) + ": ";
  if (std::string p = frame_problem(frame); !p.empty()) return make_error(ErrorCode::kInvalidArgument, what + p);
  if (std::string p = pose_problem(T_epoch_body); !p.empty()) {
    return make_error(ErrorCode::kInvalidArgument, what + "pose " + p);
  }
  if (!keyframes_.emplace(id, Made{frame, T_epoch_body}).second) {
    return make_error(ErrorCode::kInvalidArgument, what + "added twice");
  }
  return ok_status();
}

Result<bool> CorrectionTracker::accept(const Correction& correction) {
  SLICT_RETURN_IF_ERROR(validate(correction));
  if (correction.robot_id != robot_id_) {
    return make_error(ErrorCode::kInvalidArgument, "correction " + std::to_string(correction.sequence) + " is of robot " +
                                                       std::to_string(correction.robot_id) + ", this tracker's is " +
                                                       std::to_string(robot_id_));
  }
  if (current_ && correction.sequence <= current_->sequence) return false;
  current_ = correction;
  T_world_first_ = current_->T_world_first();
  listed_.clear();
  for (size_t i = 0; i < current_->poses.size(); ++i) listed_.emplace(current_->poses[i].id, i);
  return true;
}

std::optional<Pose> CorrectionTracker::world_pose(uint64_t id) const {
  if (auto it = listed_.find(id); it != listed_.end()) return current_->poses[it->second].T_world_body;
  const std::optional<Pose> T_first_body = first_frame_pose(id);
  if (!T_first_body || !current_) return T_first_body;
  return T_world_first_ * *T_first_body;
}

std::optional<Pose> CorrectionTracker::first_frame_pose(uint64_t id) const {
  const auto it = keyframes_.find(id);
  if (it == keyframes_.end()) return std::nullopt;
  return to_first_frame(it->second.frame, it->second.T_epoch_body);
}

std::vector<size_t> newest_per_robot(const std::vector<Correction>& batch) {
  std::unordered_map<uint32_t, size_t> newest;  // robot -> index
  for (size_t i = 0; i < batch.size(); ++i) {
    const auto [it, first] = newest.emplace(batch[i].robot_id, i);
    if (!first && batch[i].sequence >= batch[it->second].sequence) it->second = i;
  }
  std::vector<size_t> out;
  out.reserve(newest.size());
  for (const auto& [robot, i] : newest) out.push_back(i);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace slict
