#pragma once
// Surfel moments and their algebra (paper eq. 3-5). Moments are kept relative to an anchor (the
// centre of the node's voxel) so that they stay exact far from the origin: S is the sum of (f - anchor),
// and C, being centred, does not depend on the anchor at all.
#include <cstdint>

#include <Eigen/Core>

#include "slict/interfaces/types.hpp"

namespace slict::mapping {

/// N, S and C of a set of points (eq. 3), with S taken relative to an anchor a:
///   N = |V|,  S = sum_k (f_k - a),  C = sum_k f_k f_k^T - (sum_k f_k)(sum_k f_k)^T / N.
struct Moments {
  double n = 0;                                     // N, an exact integer
  Eigen::Vector3d s = Eigen::Vector3d::Zero();      // S relative to the anchor, m
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();      // C (centred scatter), m^2

  /// Moments of one point f (relative to the anchor): N = 1, S = f - a, C = 0.
  static Moments of_point(const Eigen::Vector3d& f_minus_anchor);
  /// Moments of a set computed directly in two passes (mean, then scatter); used as the reference.
  static Moments of_points(const Eigen::Vector3d* f_minus_anchor, size_t count);

  /// The same set with S relative to a new anchor: S' = S + N (a_old - a_new); C is unchanged.
  Moments reanchored(const Eigen::Vector3d& a_old_minus_a_new) const;
  /// Mean relative to the anchor, mu - a = S / N.
  Eigen::Vector3d mean() const { return s / n; }
  /// Covariance Gamma = C / (N - 1); zero for N < 2.
  Eigen::Matrix3d covariance() const;
};

/// eq. (4): V_i = V_m u V_n. alpha = 1 / (N_m N_n (N_m + N_n)), beta = N_n S_m - N_m S_n,
/// C_i = C_m + C_n + alpha beta beta^T, N_i = N_m + N_n, S_i = S_m + S_n. Both relative to one anchor.
void merge_into(Moments& m, const Moments& n);

/// eq. (5): removes the subset V_n from V_i (same anchor). N_i -= N_n, S_i -= S_n, then
/// alpha = 1 / (N_i N_n (N_i + N_n)), beta = N_n S_i - N_i S_n, C_i -= C_n + alpha beta beta^T.
/// When nothing or one point is left, C is exactly zero (and S too when nothing is left).
void subtract_from(Moments& i, const Moments& n);

/// The surfel of a node (eq. 3 second line): mu, eigenvalues of Gamma (ascending), planarity
/// rho = 2 (l1 - l0) / (l0 + l1 + l2) and normal n = eigenvector of l0, oriented with its first
/// non-zero component of (z, y, x) positive so that the same points give the same normal. Degenerate
/// sets (N < 2 or zero scatter) get rho = 0 and n = +z. `anchor` is added to the mean.
Surfel surfel_from_moments(const Moments& m, const Eigen::Vector3d& anchor, int depth);

/// Gap between coordinate p and the closed interval [lo, hi] along one axis (0 inside), m.
inline double axis_gap(double lo, double hi, double p) {
  const double below = lo - p;
  const double above = p - hi;
  return below > 0 ? below : (above > 0 ? above : 0.0);
}

/// Squared distance from point p to the closed axis-aligned cube [lo, hi] (0 inside). Every
/// sphere-cube test of the map sums axis_gap()^2 in this order (x, y, z), so the fast query and the
/// exhaustive one decide bit for bit identically.
inline double cube_distance2(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& p) {
  const double gx = axis_gap(lo.x(), hi.x(), p.x());
  const double gy = axis_gap(lo.y(), hi.y(), p.y());
  const double gz = axis_gap(lo.z(), hi.z(), p.z());
  return gx * gx + gy * gy + gz * gz;
}

}  // namespace slict::mapping
