#include "slict/mapping/surfel_index.hpp"

#include <iterator>

#include <CGAL/Fuzzy_iso_box.h>
#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>
#include <boost/iterator/counting_iterator.hpp>

namespace slict::mapping {

namespace {

// Means are compared, never constructed from: plain double Cartesian coordinates are exact enough.
using Kernel = CGAL::Simple_cartesian<double>;
using Point3 = Kernel::Point_3;
using BaseTraits = CGAL::Search_traits_3<Kernel>;
// The tree stores indices into the point vector (CGAL's "points with info" adapter).
using PointMap = CGAL::Pointer_property_map<Point3>::type;
using Traits = CGAL::Search_traits_adapter<std::size_t, PointMap, BaseTraits>;
using Tree = CGAL::Kd_tree<Traits>;
using Box = CGAL::Fuzzy_iso_box<Traits>;
using Sphere = CGAL::Fuzzy_sphere<Traits>;

Point3 to_cgal(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

struct SurfelIndex::Impl {
  std::vector<QueriedSurfel> surfels;
  std::vector<Point3> points;
  std::unique_ptr<Tree> tree;
};

SurfelIndex::SurfelIndex(std::vector<QueriedSurfel> surfels) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.surfels = std::move(surfels);
  m.points.reserve(m.surfels.size());
  for (const QueriedSurfel& s : m.surfels) m.points.push_back(to_cgal(s.surfel.mean));
  const PointMap map = CGAL::make_property_map(m.points);
  m.tree = std::make_unique<Tree>(boost::counting_iterator<std::size_t>(0),
                                  boost::counting_iterator<std::size_t>(m.points.size()), Tree::Splitter(),
                                  Traits(map));
  m.tree->build();  // now, not lazily on the first query (which would then not be const-safe)
}

SurfelIndex::~SurfelIndex() = default;
SurfelIndex::SurfelIndex(SurfelIndex&&) noexcept = default;
SurfelIndex& SurfelIndex::operator=(SurfelIndex&&) noexcept = default;

size_t SurfelIndex::size() const { return impl_->surfels.size(); }

std::vector<QueriedSurfel> SurfelIndex::query(const SurfelQuery& q) const {
  const Impl& m = *impl_;
  std::vector<std::size_t> hits;
  const Traits& traits = m.tree->traits();
  if (q.region.shape == QueryRegion::Shape::kBox) {
    m.tree->search(std::back_inserter(hits), Box(to_cgal(q.region.min), to_cgal(q.region.max), 0.0, traits));
  } else {
    m.tree->search(std::back_inserter(hits), Sphere(to_cgal(q.region.centre), q.region.radius, 0.0, traits));
  }
  std::vector<QueriedSurfel> out;
  const uint32_t min_points = std::max<uint32_t>(1, q.min_points);
  for (std::size_t i : hits) {
    const QueriedSurfel& s = m.surfels[i];
    if (q.depth >= 0 && s.key.depth != q.depth) continue;
    if (s.surfel.count < min_points) continue;
    out.push_back(s);
  }
  sort_surfels(out);
  return out;
}

std::vector<QueriedSurfel> collect_surfels(const SurfelMap& map) {
  std::vector<QueriedSurfel> out;
  map.for_each_node([&](const NodeView& v) {
    if (v.moments.n >= 1) out.push_back(QueriedSurfel{v.key, v.surfel()});
  });
  return out;
}

}  // namespace slict::mapping
