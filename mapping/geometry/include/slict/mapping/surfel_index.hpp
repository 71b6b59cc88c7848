#pragma once
// A CGAL Kd-tree over surfel means (CGAL's spatial searching: Kd_tree, Fuzzy_iso_box, Fuzzy_sphere), built
// once from a list of surfels and then queried by box or sphere. The answer equals query_surfels() on the
// map the surfels came from (map_query.hpp). CGAL stays inside src/surfel_index.cpp. mapping/README.md has
// the measurements against the octree's own traversal and why the map server uses which.
#include <memory>
#include <vector>

#include "slict/mapping/map_query.hpp"

namespace slict::mapping {

class SurfelIndex {
 public:
  /// Indexes `surfels` (every node with N >= 1 from collect_surfels(), or any subset).
  explicit SurfelIndex(std::vector<QueriedSurfel> surfels);
  ~SurfelIndex();
  SurfelIndex(SurfelIndex&&) noexcept;
  SurfelIndex& operator=(SurfelIndex&&) noexcept;

  size_t size() const;
  /// The indexed surfels whose mean lies in the query's region, at its depth and with N >= min_points, in
  /// canonical order (sort_surfels). The query is not checked here (check_region, check_depth).
  std::vector<QueriedSurfel> query(const SurfelQuery& query) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Every node of the map with N >= 1 as a surfel (what SurfelIndex is built from).
std::vector<QueriedSurfel> collect_surfels(const SurfelMap& map);

}  // namespace slict::mapping
