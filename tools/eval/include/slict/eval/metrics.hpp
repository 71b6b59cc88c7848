#pragma once
// Trajectory error metrics on associated pose pairs (reference, aligned estimate).
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/types.hpp"

namespace slict::eval {

/// Summary of a list of non-negative errors. std is the population standard deviation (divide by n).
/// All zero when count == 0.
struct Stats {
  size_t count = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;
};
Stats compute_stats(std::vector<double> values);

struct AxisStats {
  double rmse = 0, mean = 0, max_abs = 0;  // mean is signed (a bias), max_abs of |e|
};

/// Absolute trajectory error. e_i = p_ref_i - p_est_i (reference world frame); rotation error
/// angle(R_ref_i^T R_est_i) in degrees.
struct AteResult {
  Stats translation_m;
  Stats rotation_deg;
  AxisStats axis_m[3];
  std::vector<double> translation_errors_m;  // per pair, for plots
  std::vector<double> rotation_errors_deg;
};
AteResult compute_ate(const std::vector<Pose>& ref, const std::vector<Pose>& est);

/// Per-frame relative error between pairs i and i + delta: E = (T_ref_i^-1 T_ref_j)^-1 (T_est_i^-1 T_est_j),
/// translation |t_E| in m and rotation angle(R_E) in degrees.
struct FrameRpeResult {
  size_t delta = 1;
  Stats translation_m;
  Stats rotation_deg;
};
FrameRpeResult compute_frame_rpe(const std::vector<Pose>& ref, const std::vector<Pose>& est, size_t delta);

/// KITTI-style segment error (devkit evaluate_odometry.cpp): from every `step`-th pose i, j is the first
/// pose whose reference path length from i reaches L (within 1e-9 L); the error E is formed as in the
/// per-frame RPE. Unlike the devkit (which divides by the nominal L and takes the first pose strictly
/// beyond it), errors are divided by the segment's actual reference path length d_ij, so a constant
/// relative drift is reported exactly: translation % = 100 |t_E| / d_ij, rotation deg/m = angle(R_E) / d_ij.
struct SegmentRpe {
  double length_m = 0;
  size_t count = 0;           // segments of this length found
  double translation_pct = 0; // mean over the segments
  double rotation_deg_per_m = 0;
};
struct SegmentRpeResult {
  std::vector<SegmentRpe> per_length;  // one per requested length, count 0 when the path is shorter
  size_t count = 0;                    // all segments
  double translation_pct = 0;          // mean over all segments of all lengths (the KITTI score)
  double rotation_deg_per_m = 0;
};
SegmentRpeResult compute_segment_rpe(const std::vector<Pose>& ref, const std::vector<Pose>& est,
                                     const std::vector<double>& lengths_m, size_t step);

/// Rotation angle of R in degrees, in [0, 180].
double rotation_angle_deg(const Eigen::Matrix3d& R);

}  // namespace slict::eval
