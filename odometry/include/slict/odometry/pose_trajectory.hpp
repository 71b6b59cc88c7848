#pragma once
// A time-ordered sequence of poses T_world_body with interpolation between neighbours (paper eq. 6:
// slerp of the rotation and linear position, the same geodesic as eq. 7 and lie::interpolate).
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/interfaces/types.hpp"

namespace slict::odometry {

class PoseTrajectory {
 public:
  PoseTrajectory() = default;
  /// Fails on an empty list or stamps that are not strictly increasing (naming the index).
  static Result<PoseTrajectory> create(std::vector<StampedPose> poses);

  bool empty() const { return poses_.empty(); }
  size_t size() const { return poses_.size(); }
  const std::vector<StampedPose>& poses() const { return poses_; }
  Time start() const { return poses_.front().stamp; }
  Time end() const { return poses_.back().stamp; }
  bool covers(Time t) const { return !empty() && start() <= t && t <= end(); }

  /// eq. (6): with tau_a <= t <= tau_b the two poses around t and s = (t - tau_a) / (tau_b - tau_a),
  /// R = R_a Exp(s Log(R_a^T R_b)), p = (1 - s) p_a + s p_b. Outside [start, end] it extrapolates along the
  /// first or last segment (s < 0 or s > 1); a one-pose trajectory is constant. Requires !empty().
  Pose pose_at(Time t) const;

  /// The index i of the segment [poses[i], poses[i+1]] used for t (0 for a one-pose trajectory).
  size_t segment_index(Time t) const;
  /// pose_at() restricted to segment i (any t; s is not clamped).
  Pose pose_in_segment(size_t i, Time t) const;

 private:
  explicit PoseTrajectory(std::vector<StampedPose> poses);

  std::vector<StampedPose> poses_;
  std::vector<int64_t> stamps_ns_;           // poses_[i].stamp, for the search
  std::vector<Eigen::Vector3d> segment_phi_;  // Log(R_i^T R_i+1), one per segment
};

}  // namespace slict::odometry
