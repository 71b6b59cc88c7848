#include "point_kdtree.hpp"

namespace slict::loop::detail {

// GCC 12 reports a false -Wnull-dereference inside std::vector construction inlined from nanoflann's
// index build; the index vectors are sized from the point count and never null.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
PointKdTree::PointKdTree(const std::vector<Eigen::Vector3d>& points)
    : adaptor_{&points}, tree_(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}
#pragma GCC diagnostic pop

}  // namespace slict::loop::detail
