// IcpTarget: a k-d tree over the target points and a normal per point from the PCA of its k nearest
// neighbours (the eigenvector of the smallest eigenvalue of their covariance).
#include <algorithm>
#include <cstdint>
#include <vector>

#include <Eigen/Eigenvalues>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "point_kdtree.hpp"
#include "slict/loop/icp.hpp"

namespace slict::loop {

namespace {

/// Unit normal of the k nearest neighbours of `p`, or zero when their surface variation
/// lambda0 / (lambda0 + lambda1 + lambda2) exceeds the limit (edges, corners, scattered points) or their
/// planarity 2 (lambda1 - lambda0) / sum is below the limit (a line, e.g. one lidar ring).
Eigen::Vector3d pca_normal(const detail::PointKdTree& tree, const Points& points, const Eigen::Vector3d& p,
                           size_t k, const IcpOptions& options) {
  std::vector<size_t> idx(k);
  std::vector<double> d2(k);
  const size_t n = tree.knn(p, k, idx.data(), d2.data());
  if (n < 3) return Eigen::Vector3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) mean += points[idx[i]];
  mean /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = points[idx[i]] - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);
  const double sum = lambda.sum();
  if (!(sum > 0) || lambda[0] / sum > options.max_surface_variation) return Eigen::Vector3d::Zero();
  if (2 * (lambda[1] - lambda[0]) / sum < options.min_planarity) return Eigen::Vector3d::Zero();
  return eig.eigenvectors().col(0).normalized();
}

}  // namespace

struct IcpTarget::Impl {
  Impl(Points pts, const IcpOptions& o)
      : points(std::move(pts)), tree(points), options(o), normals(points.size(), Eigen::Vector3d::Zero()),
        computed(points.size(), 0), uncomputed(points.size()) {}
  Points points;  // declared before tree: the tree reads it
  detail::PointKdTree tree;
  IcpOptions options;
  Points normals;
  std::vector<uint8_t> computed;  // 1 where normals[i] holds the PCA normal
  size_t uncomputed;              // zeros in `computed`
};

Result<IcpTarget> IcpTarget::build(Points points, const IcpOptions& options) {
  SLICT_RETURN_IF_ERROR(options.validate());
  const auto k = static_cast<size_t>(options.normal_neighbours);
  if (points.size() < k) {
    return make_error(ErrorCode::kInvalidArgument, "ICP target: " + std::to_string(points.size()) +
                                                       " points, fewer than normal_neighbours (" +
                                                       std::to_string(k) + ")");
  }
  auto impl = std::make_unique<Impl>(std::move(points), options);
  return IcpTarget(std::move(impl));
}

IcpTarget::IcpTarget(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
IcpTarget::IcpTarget(IcpTarget&&) noexcept = default;
IcpTarget& IcpTarget::operator=(IcpTarget&&) noexcept = default;
IcpTarget::~IcpTarget() = default;

size_t IcpTarget::size() const { return impl_->points.size(); }
const Points& IcpTarget::points() const { return impl_->points; }
const Points& IcpTarget::normals() const {
  if (impl_->uncomputed > 0) {
    std::vector<size_t> all(impl_->points.size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = i;
    prepare_normals(all);
  }
  return impl_->normals;
}

size_t IcpTarget::planar_count() const {
  const Points& n = normals();
  return static_cast<size_t>(std::count_if(n.begin(), n.end(), [](const Eigen::Vector3d& v) { return v.squaredNorm() > 0; }));
}

void IcpTarget::prepare_normals(const std::vector<size_t>& indices) const {
  Impl& m = *impl_;
  std::vector<size_t> missing;  // each index once, however often `indices` names it
  for (size_t j : indices) {
    if (j < m.computed.size() && m.computed[j] == 0) {
      m.computed[j] = 1;
      missing.push_back(j);
    }
  }
  m.uncomputed -= missing.size();
  const auto k = static_cast<size_t>(m.options.normal_neighbours);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, missing.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      m.normals[missing[i]] = pca_normal(m.tree, m.points, m.points[missing[i]], k, m.options);
    }
  });
}

const Eigen::Vector3d& IcpTarget::normal(size_t j) const { return impl_->normals[j]; }

bool IcpTarget::nearest(const Eigen::Vector3d& p_target, double max_distance, size_t& index, size_t hint) const {
  double d2 = 0;
  return impl_->tree.nearest(p_target, max_distance * max_distance, index, d2, hint);
}

}  // namespace slict::loop
