// Point-to-plane ICP by Gauss-Newton with iteratively reweighted robust kernels.
//
// Residual of source point p matched to target point q with normal n, at T = (R, t):
//   r = n^T (R p + t - q).
// Under the right perturbation T (+) [phi; rho] = (R Exp(phi), t + R rho) (icp.hpp), with a = R^T n:
//   dr/dphi = (p x a)^T,   dr/drho = a^T.
// Each iteration solves (sum w J^T J) delta = -(sum w J^T r) and sets T <- T (+) delta.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/partitioner.h>

#include "slict/interfaces/lie.hpp"
#include "slict/loop/icp.hpp"
#include "slict/loop/robust_kernel.hpp"

namespace slict::loop {
namespace {

/// The normal equations of one iteration, summed over correspondences.
struct NormalEquations {
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  size_t count = 0;      // correspondences used
  double sum_r2 = 0;     // sum of squared (unweighted) residuals

  void add(const NormalEquations& o) {
    H += o.H;
    g += o.g;
    count += o.count;
    sum_r2 += o.sum_r2;
  }
};

/// The sums are bitwise reproducible: the source is cut into the same chunks and the partial sums joined
/// in the same tree on every run, whatever the scheduling and the number of threads
/// (parallel_deterministic_reduce with a simple_partitioner), so a loaded machine gives the same ICP result.
/// `match`: per source point its target match (SIZE_MAX: none), in: the previous iteration's, which narrow
/// the nearest-point searches without changing their answers, out: this one's.
NormalEquations accumulate(const Points& source, const IcpTarget& target, const Pose& T, double max_distance,
                           RobustKernel kernel, double kernel_scale, std::vector<size_t>& match) {
  const Eigen::Matrix3d R = T.R();
  const Points& q_pts = target.points();
  // The correspondences first, then the normals they need (computed once per target), then the sums.
  match.resize(source.size(), SIZE_MAX);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, source.size(), 512), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i != range.end(); ++i) {
      size_t j = 0;
      match[i] = target.nearest(R * source[i] + T.p, max_distance, j, match[i]) ? j : SIZE_MAX;
    }
  });
  target.prepare_normals(match);
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<size_t>(0, source.size(), 512), NormalEquations{},
      [&](const tbb::blocked_range<size_t>& range, NormalEquations acc) {
        for (size_t i = range.begin(); i != range.end(); ++i) {
          const Eigen::Vector3d& p = source[i];
          const size_t j = match[i];
          if (j == SIZE_MAX) continue;
          const Eigen::Vector3d& n = target.normal(j);
          if (n.squaredNorm() == 0) continue;
          const double r = n.dot(R * p + T.p - q_pts[j]);
          const Eigen::Vector3d a = R.transpose() * n;
          Vector6d J;
          J << p.cross(a), a;
          const double w = robust_weight(kernel, r, kernel_scale);
          acc.H.noalias() += w * J * J.transpose();
          acc.g.noalias() += w * r * J;
          acc.count += 1;
          acc.sum_r2 += r * r;
        }
        return acc;
      },
      [](NormalEquations a, const NormalEquations& b) {
        a.add(b);
        return a;
      },
      tbb::simple_partitioner());
}

/// Runs one stage of the schedule; returns false (with a message) when the system cannot be solved.
bool run_stage(const Points& source, const IcpTarget& target, double distance, const IcpOptions& options,
               IcpResult& result, bool& stage_converged, std::vector<size_t>& match) {
  stage_converged = false;
  const double kernel_scale = options.kernel_scale_ratio * distance;
  for (int it = 0; it < options.max_iterations; ++it) {
    const NormalEquations ne =
        accumulate(source, target, result.T_target_source, distance, options.kernel, kernel_scale, match);
    ++result.iterations;
    if (ne.count < static_cast<size_t>(options.min_correspondences)) {
      result.message = std::to_string(ne.count) + " correspondences within " + std::to_string(distance) +
                       " m, fewer than min_correspondences (" + std::to_string(options.min_correspondences) + ")";
      return false;
    }
    // A tiny Levenberg damping keeps a degenerate direction (a corridor's axis) from wandering on noise.
    const Matrix6d H = ne.H + 1e-6 * ne.H.trace() / 6.0 * Matrix6d::Identity();
    const Eigen::LDLT<Matrix6d> ldlt(H);
    const Vector6d delta = ldlt.solve(-ne.g);
    if (ldlt.info() != Eigen::Success || !delta.allFinite()) {
      result.message = "singular Gauss-Newton system at " + std::to_string(distance) + " m";
      return false;
    }
    result.T_target_source = oplus(result.T_target_source, delta);
    if (delta.head<3>().norm() < options.convergence_rotation &&
        delta.tail<3>().norm() < options.convergence_translation) {
      stage_converged = true;
      return true;
    }
  }
  return true;
}

/// Inliers, fitness and information at the final pose, with the final stage's distance.
void final_statistics(const Points& source, const IcpTarget& target, const IcpOptions& options, IcpResult& result,
                      std::vector<size_t>& match) {
  const double distance = options.correspondence_distances.back();
  const NormalEquations ne = accumulate(source, target, result.T_target_source, distance, options.kernel,
                                        options.kernel_scale_ratio * distance, match);
  result.inliers = ne.count;
  result.inlier_ratio = static_cast<double>(ne.count) / static_cast<double>(source.size());
  result.fitness = ne.count > 0 ? std::sqrt(ne.sum_r2 / static_cast<double>(ne.count)) : 0.0;
  const double sigma = std::max(result.fitness, options.residual_sigma_floor);
  result.information = ne.H / (sigma * sigma);
}

}  // namespace

Pose oplus(const Pose& T, const Vector6d& delta) {
  const Eigen::Quaterniond dq = lie::exp_quat(delta.head<3>());
  return Pose(T.q * dq, T.p + T.q * delta.tail<3>());
}

Result<IcpResult> register_point_to_plane(const Points& source_points, const IcpTarget& target,
                                          const Pose& T_target_source_guess, const IcpOptions& options) {
  SLICT_RETURN_IF_ERROR(options.validate());
  const Points source = voxel_downsample(source_points, options.source_voxel_size);
  if (source.empty()) return make_error(ErrorCode::kInvalidArgument, "ICP: the source cloud is empty");
  IcpResult result;
  result.T_target_source = T_target_source_guess;
  result.source_points = source.size();
  // (A target with fewer usable normals than min_correspondences fails in the first stage, naming the
  // correspondences it found; counting the normals up front would compute all of them.)
  bool stage_converged = false;
  std::vector<size_t> match(source.size(), SIZE_MAX);  // each iteration's matches, the next one's hints
  for (double distance : options.correspondence_distances) {
    if (!run_stage(source, target, distance, options, result, stage_converged, match)) return result;
  }
  final_statistics(source, target, options, result, match);
  result.converged = stage_converged;
  if (!stage_converged) {
    result.message = "no convergence within " + std::to_string(options.max_iterations) + " iterations of the final stage";
  }
  return result;
}

}  // namespace slict::loop
