#pragma once
// A static nanoflann k-d tree over a vector of 3-D points (internal to slict_loop: nanoflann stays out
// of the public headers). Queries are const and safe from several threads.
#include <cstddef>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <nanoflann.hpp>

namespace slict::loop::detail {

/// `points` must outlive the tree and stay unchanged (the tree is built in the constructor).
class PointKdTree {
 public:
  explicit PointKdTree(const std::vector<Eigen::Vector3d>& points);
  PointKdTree(const PointKdTree&) = delete;
  PointKdTree& operator=(const PointKdTree&) = delete;

  size_t size() const { return adaptor_.points->size(); }

  /// Up to k nearest points: indices and squared distances, nearest first.
  size_t knn(const Eigen::Vector3d& q, size_t k, size_t* indices, double* distances_sq) const {
    if (size() == 0 || k == 0) return 0;
    return tree_.knnSearch(q.data(), k, indices, distances_sq);
  }

  /// The nearest point within sqrt(max_distance_sq), or false.
  bool nearest(const Eigen::Vector3d& q, double max_distance_sq, size_t& index, double& distance_sq) const {
    if (knn(q, 1, &index, &distance_sq) == 0) return false;
    return distance_sq <= max_distance_sq;
  }

 private:
  struct Adaptor {
    const std::vector<Eigen::Vector3d>* points;
    size_t kdtree_get_point_count() const { return points->size(); }
    double kdtree_get_pt(size_t i, size_t dim) const { return (*points)[i][static_cast<Eigen::Index>(dim)]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const { return false; }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Adaptor>, Adaptor, 3, size_t>;

  Adaptor adaptor_;
  Tree tree_;
};

}  // namespace slict::loop::detail
