#include "slict/mapping/surfel_math.hpp"

#include <Eigen/Eigenvalues>

namespace slict::mapping {

Moments Moments::of_point(const Eigen::Vector3d& f_minus_anchor) {
  Moments m;
  m.n = 1;
  m.s = f_minus_anchor;
  return m;
}

Moments Moments::of_points(const Eigen::Vector3d* f, size_t count) {
  Moments m;
  if (count == 0) return m;
  m.n = static_cast<double>(count);
  for (size_t k = 0; k < count; ++k) m.s += f[k];
  const Eigen::Vector3d mu = m.s / m.n;
  for (size_t k = 0; k < count; ++k) {
    const Eigen::Vector3d e = f[k] - mu;
    m.c.noalias() += e * e.transpose();
  }
  return m;
}

Moments Moments::reanchored(const Eigen::Vector3d& a_old_minus_a_new) const {
  Moments m = *this;
  m.s += n * a_old_minus_a_new;
  return m;
}

Eigen::Matrix3d Moments::covariance() const {
  if (n < 2) return Eigen::Matrix3d::Zero();
  return c / (n - 1);
}

void merge_into(Moments& m, const Moments& n) {
  if (n.n == 0) return;
  if (m.n == 0) {
    m = n;
    return;
  }
  // eq. (4)
  const double alpha = 1.0 / (m.n * n.n * (m.n + n.n));
  const Eigen::Vector3d beta = n.n * m.s - m.n * n.s;
  m.c += n.c + alpha * beta * beta.transpose();
  m.n += n.n;
  m.s += n.s;
}

void subtract_from(Moments& i, const Moments& n) {
  if (n.n == 0) return;
  // eq. (5)
  i.n -= n.n;
  i.s -= n.s;
  if (i.n <= 0) {
    i = Moments{};
    return;
  }
  const double alpha = 1.0 / (i.n * n.n * (i.n + n.n));
  const Eigen::Vector3d beta = n.n * i.s - i.n * n.s;
  i.c -= n.c + alpha * beta * beta.transpose();
  if (i.n == 1) i.c.setZero();  // a single point has no scatter; drop the rounding residue
}

namespace {

/// Makes the first non-zero component of (z, y, x) positive.
Eigen::Vector3d oriented(Eigen::Vector3d n) {
  for (int a = 2; a >= 0; --a) {
    if (n[a] > 0) return n;
    if (n[a] < 0) return -n;
  }
  return Eigen::Vector3d::UnitZ();
}

}  // namespace

Surfel surfel_from_moments(const Moments& m, const Eigen::Vector3d& anchor, int depth) {
  Surfel s;
  s.depth = depth;
  s.count = m.n >= 4294967295.0 ? 4294967295u : static_cast<uint32_t>(m.n);
  if (m.n <= 0) {
    s.mean = anchor;
    return s;
  }
  s.mean = anchor + m.s / m.n;
  if (m.n < 2) return s;
  const Eigen::Matrix3d cov = m.covariance();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);
  Eigen::Vector3d l = eig.eigenvalues().cwiseMax(0.0);  // ascending; clamp rounding below zero
  const double sum = l.sum();
  s.eigenvalues = l;
  if (!(sum > 0) || !eig.eigenvectors().allFinite()) return s;
  s.planarity = 2.0 * (l[1] - l[0]) / sum;
  s.normal = oriented(eig.eigenvectors().col(0).normalized());
  return s;
}

}  // namespace slict::mapping
