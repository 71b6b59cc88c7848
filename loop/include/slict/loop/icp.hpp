#pragma once
// Point-to-plane ICP (METHOD.md step 9: "ICP gives the relative pose"). The target is a point set with a
// k-d tree and normals from local PCA; the source is voxel-downsampled; Gauss-Newton on SE(3) with an
// iteratively reweighted robust kernel over a coarse-to-fine schedule of correspondence distances.
//
// Perturbation convention (also that of IcpResult::information and of the pose graph's residual):
//   T (+) [phi; rho] = (R Exp(phi), t + R rho), phi in rad, rho in m, both in the source frame,
// so T_target_source (+) delta composes on the right, and relative poses share the same tangent.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/loop/cloud_ops.hpp"
#include "slict/loop/options.hpp"

namespace slict::loop {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// A registration target: points, a k-d tree over them and a unit normal per point (zero where the
/// neighbourhood is not planar enough: such points take no part in point-to-plane residuals).
///
/// Normals are computed when first needed (prepare_normals, TBB-parallel) and kept: a registration
/// matches a few thousand source points against a submap of tens of thousands, so most target points
/// never need one. A normal depends only on its point's neighbourhood in the target, so the results are
/// those of computing every normal up front. The cache makes a target unfit for concurrent use.
class IcpTarget {
 public:
  /// Builds the tree (normals come lazily, k = options.normal_neighbours). Fails on fewer points than
  /// the PCA needs.
  static Result<IcpTarget> build(Points points, const IcpOptions& options);

  IcpTarget(IcpTarget&&) noexcept;
  IcpTarget& operator=(IcpTarget&&) noexcept;
  ~IcpTarget();

  size_t size() const;
  const Points& points() const;
  /// Every normal (all computed first).
  const Points& normals() const;
  /// Points with a usable normal (all normals computed first).
  size_t planar_count() const;
  /// Computes the normals of the given target indices not computed yet (SIZE_MAX entries are skipped).
  void prepare_normals(const std::vector<size_t>& indices) const;
  /// The normal of target point j; prepare_normals() must have covered j.
  const Eigen::Vector3d& normal(size_t j) const;
  /// Index of the nearest target point within max_distance (m), or false. `hint`: a target index likely
  /// near (the previous iteration's match) that narrows the search; the answer does not depend on it.
  bool nearest(const Eigen::Vector3d& p_target, double max_distance, size_t& index, size_t hint = SIZE_MAX) const;

 private:
  struct Impl;
  explicit IcpTarget(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct IcpResult {
  bool converged = false;           // the final stage ended by a step below the convergence thresholds
  int iterations = 0;               // Gauss-Newton iterations over all stages
  size_t source_points = 0;         // after downsampling
  size_t inliers = 0;               // correspondences within the final stage's distance
  double inlier_ratio = 0;          // inliers / source_points
  double fitness = 0;               // m, RMSE of the inliers' point-to-plane residuals
  Pose T_target_source;             // the estimate (the guess when nothing could be computed)
  Matrix6d information = Matrix6d::Zero();  // of T_target_source in [phi; rho] (see above), 1/rad^2, 1/m^2
  std::string message;              // why it did not converge, when it did not
};

/// Registers `source` (points in the source frame; downsampled here by options.source_voxel_size)
/// to `target`, starting from T_target_source_guess. Bad arguments (empty source, invalid options)
/// are errors; a registration that fails (too few correspondences, singular system) is a result with
/// converged = false and a message.
Result<IcpResult> register_point_to_plane(const Points& source, const IcpTarget& target,
                                          const Pose& T_target_source_guess, const IcpOptions& options);

/// Applies the right perturbation T (+) delta defined above.
Pose oplus(const Pose& T, const Vector6d& delta);

}  // namespace slict::loop
