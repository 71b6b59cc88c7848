// Pose interpolation between neighbouring stamped poses (pose_trajectory.hpp, paper eq. 6).
#include "slict/odometry/pose_trajectory.hpp"

#include <algorithm>
#include <cassert>
#include <string>
#include <utility>

#include "slict/interfaces/lie.hpp"

namespace slict::odometry {

Result<PoseTrajectory> PoseTrajectory::create(std::vector<StampedPose> poses) {
  if (poses.empty()) return make_error(ErrorCode::kInvalidArgument, "pose trajectory: no poses");
  for (size_t i = 1; i < poses.size(); ++i) {
    if (poses[i].stamp <= poses[i - 1].stamp) {
      return make_error(ErrorCode::kInvalidArgument,
                        "pose trajectory: stamps not strictly increasing at index " + std::to_string(i) + " (" +
                            poses[i - 1].stamp.to_string() + " then " + poses[i].stamp.to_string() + ")");
    }
  }
  return PoseTrajectory(std::move(poses));
}

PoseTrajectory::PoseTrajectory(std::vector<StampedPose> poses) : poses_(std::move(poses)) {
  stamps_ns_.reserve(poses_.size());
  for (const StampedPose& sp : poses_) stamps_ns_.push_back(sp.stamp.ns());
  segment_phi_.reserve(poses_.size());
  for (size_t i = 1; i < poses_.size(); ++i) {
    segment_phi_.push_back(lie::log_quat(poses_[i - 1].pose.q.conjugate() * poses_[i].pose.q));
  }
}

size_t PoseTrajectory::segment_index(Time t) const {
  if (poses_.size() < 2) return 0;
  const auto first_after = std::upper_bound(stamps_ns_.begin(), stamps_ns_.end(), t.ns());
  const auto k = static_cast<size_t>(first_after - stamps_ns_.begin());
  return std::clamp<size_t>(k == 0 ? 0 : k - 1, 0, poses_.size() - 2);
}

Pose PoseTrajectory::pose_in_segment(size_t i, Time t) const {
  assert(!poses_.empty() && (poses_.size() < 2 || i + 1 < poses_.size()));
  if (poses_.size() < 2) return poses_.front().pose;
  const Pose& a = poses_[i].pose;
  const Pose& b = poses_[i + 1].pose;
  const double s = static_cast<double>(t.ns() - stamps_ns_[i]) / static_cast<double>(stamps_ns_[i + 1] - stamps_ns_[i]);
  // eq. (6)/(7): R_a Exp(s Log(R_a^T R_b)), (1 - s) p_a + s p_b
  return Pose(a.q * lie::exp_quat(s * segment_phi_[i]), (1.0 - s) * a.p + s * b.p);
}

Pose PoseTrajectory::pose_at(Time t) const { return pose_in_segment(segment_index(t), t); }

}  // namespace slict::odometry
