#include "slict/mapping/surface_mesh.hpp"

#include <cmath>
#include <cstring>
#include <iterator>
#include <string>
#include <unordered_map>

#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

namespace slict::mapping {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using Facet = std::array<std::size_t, 3>;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

/// The triangulation's vertices are copies of the input points: their bits find the input index.
struct PointKey {
  std::size_t operator()(const Point3& p) const {
    uint64_t h = 1469598103934665603ull;
    for (int a = 0; a < 3; ++a) {
      uint64_t b;
      const double v = p[a];
      std::memcpy(&b, &v, 8);
      h = (h ^ b) * 1099511628211ull;
    }
    return static_cast<std::size_t>(h);
  }
};

/// The advancing front's priority: the smallest Delaunay sphere radius (CGAL's default), or infinity
/// (never taken) for a facet with an edge longer than max_edge or a normal away from its surfels'.
struct SurfelPriority {
  const std::unordered_map<Point3, std::size_t, PointKey>* index;
  std::span<const Surfel> surfels;
  double max_edge2;
  double min_cos;

  template <class AdvancingFront, class CellHandle>
  double operator()(const AdvancingFront& adv, CellHandle& c, const int& facet) const {
    const Point3& a = c->vertex((facet + 1) % 4)->point();
    const Point3& b = c->vertex((facet + 2) % 4)->point();
    const Point3& d = c->vertex((facet + 3) % 4)->point();
    if (CGAL::squared_distance(a, b) > max_edge2 || CGAL::squared_distance(b, d) > max_edge2 ||
        CGAL::squared_distance(a, d) > max_edge2) {
      return adv.infinity();
    }
    const Kernel::Vector_3 n = CGAL::cross_product(b - a, d - a);
    const double n2 = n.squared_length();
    if (!(n2 > 0)) return adv.infinity();
    const Eigen::Vector3d nt = Eigen::Vector3d(n.x(), n.y(), n.z()) / std::sqrt(n2);
    for (const Point3* p : {&a, &b, &d}) {
      const auto it = index->find(*p);
      if (it == index->end()) return adv.infinity();
      if (std::abs(nt.dot(surfels[it->second].normal)) < min_cos) return adv.infinity();
    }
    return adv.smallest_radius_delaunay_sphere(c, facet);
  }
};

}  // namespace

Result<TriangleMesh> reconstruct_surface(std::span<const Surfel> surfels, const MeshOptions& options) {
  if (!(options.max_edge > 0) || !std::isfinite(options.max_edge)) {
    return make_error(ErrorCode::kInvalidArgument, "mesh: max_edge " + std::to_string(options.max_edge) + " is not positive");
  }
  if (!(options.max_normal_angle_deg > 0 && options.max_normal_angle_deg <= 90)) {
    return make_error(ErrorCode::kInvalidArgument, "mesh: max_normal_angle_deg " +
                                                       std::to_string(options.max_normal_angle_deg) + " is outside (0, 90]");
  }
  std::vector<Point3> points;
  points.reserve(surfels.size());
  std::unordered_map<Point3, std::size_t, PointKey> index;
  for (size_t i = 0; i < surfels.size(); ++i) {
    if (!surfels[i].mean.allFinite() || !surfels[i].normal.allFinite()) {
      return make_error(ErrorCode::kInvalidArgument, "mesh: surfel " + std::to_string(i) + " is not finite");
    }
    const Point3 p(surfels[i].mean.x(), surfels[i].mean.y(), surfels[i].mean.z());
    if (index.emplace(p, i).second) points.push_back(p);  // a duplicate mean would be one vertex
  }
  TriangleMesh mesh;
  if (points.size() < 4) return mesh;
  std::vector<Facet> facets;
  SurfelPriority priority{&index, surfels, options.max_edge * options.max_edge,
                          std::cos(options.max_normal_angle_deg * kDegToRad)};
  CGAL::advancing_front_surface_reconstruction(points.begin(), points.end(), std::back_inserter(facets), priority);
  // Keep only the vertices the faces use, numbered in first use.
  std::vector<uint32_t> renumber(points.size(), UINT32_MAX);
  mesh.faces.reserve(facets.size());
  for (const Facet& f : facets) {
    std::array<uint32_t, 3> face{};
    for (int k = 0; k < 3; ++k) {
      const std::size_t v = f[static_cast<size_t>(k)];
      if (renumber[v] == UINT32_MAX) {
        renumber[v] = static_cast<uint32_t>(mesh.vertices.size());
        const Surfel& s = surfels[index.at(points[v])];
        mesh.vertices.push_back(s.mean);
        mesh.normals.push_back(s.normal);
      }
      face[static_cast<size_t>(k)] = renumber[v];
    }
    mesh.faces.push_back(face);
  }
  return mesh;
}

}  // namespace slict::mapping
