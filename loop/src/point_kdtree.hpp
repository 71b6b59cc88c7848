#pragma once
// A static nanoflann k-d tree over a vector of 3-D points (internal to slict_loop: nanoflann stays out
// of the public headers). Queries are const and safe from several threads.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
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

  /// The nearest point within sqrt(max_distance_sq), or false: the point knn(q, 1) finds (the first one the
  /// search meets among equally near ones), when it lies that close. The search keeps to the ball: it starts
  /// with the bound as its worst distance, and with `hint` (any point index, SIZE_MAX for none) with that
  /// point's distance when it is nearer, so it skips every part of the tree farther than that. Only parts
  /// holding no point nearer than the bound are skipped, and the parts searched are met in the same order, so
  /// the answer is knn's.
  bool nearest(const Eigen::Vector3d& q, double max_distance_sq, size_t& index, double& distance_sq,
               size_t hint = SIZE_MAX) const {
    if (size() == 0) return false;
    // Strictly nearer than the bound is taken (nanoflann's test): just above max_distance_sq, and above the
    // hint's distance by more than the rounding of the tree's own sum of squares.
    double bound = std::nextafter(max_distance_sq, std::numeric_limits<double>::infinity());
    if (hint < size()) {
      const double d = ((*adaptor_.points)[hint] - q).squaredNorm();
      bound = std::min(bound, std::nextafter(d * (1.0 + 1e-9), std::numeric_limits<double>::infinity()));
    }
    NearestWithin result{bound};
    tree_.findNeighbors(result, q.data(), nanoflann::SearchParams());
    if (!result.found) return false;
    index = result.index;
    distance_sq = result.bound;
    return true;
  }

 private:
  /// A nanoflann result set of one: the nearest point strictly within `bound` (squared), the first met
  /// among equals, as KNNResultSet(1) keeps it.
  struct NearestWithin {
    double bound;
    size_t index = SIZE_MAX;
    bool found = false;
    double worstDist() const { return bound; }
    bool addPoint(double dist, size_t i) {
      if (dist < bound) {
        bound = dist;
        index = i;
        found = true;
      }
      return true;
    }
    bool full() const { return found; }
  };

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
