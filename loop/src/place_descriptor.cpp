#include "slict/loop/place_descriptor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace slict::loop {

double yaw_of(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

Eigen::Quaterniond tilt_of(const Eigen::Quaterniond& q) {
  return (Eigen::Quaterniond(Eigen::AngleAxisd(-yaw_of(q), Eigen::Vector3d::UnitZ())) * q).normalized();
}

PlaceDescriptor make_place_descriptor(const Points& points_level, const PlaceDescriptorParams& params) {
  PlaceDescriptor d;
  d.cells = Eigen::MatrixXd::Zero(params.rings, params.sectors);
  const double sector_width = 2 * std::numbers::pi / params.sectors;
  const double ring_width = params.max_radius / params.rings;
  for (const Eigen::Vector3d& p : points_level) {
    const double r = std::hypot(p.x(), p.y());
    if (!(r < params.max_radius) || r <= 0) continue;
    double azimuth = std::atan2(p.y(), p.x());
    if (azimuth < 0) azimuth += 2 * std::numbers::pi;
    const int ring = std::min(params.rings - 1, static_cast<int>(r / ring_width));
    const int sector = std::min(params.sectors - 1, static_cast<int>(azimuth / sector_width));
    const double h = p.z() + params.height_offset;
    if (h > d.cells(ring, sector)) d.cells(ring, sector) = h;
  }
  d.ring_key = (d.cells.array() > 0).cast<double>().rowwise().sum() / params.sectors;
  return d;
}

double ring_key_distance(const PlaceDescriptor& a, const PlaceDescriptor& b) {
  return (a.ring_key - b.ring_key).norm();
}

namespace {

/// Mean (1 - cos) over the columns occupied in both, query column j against map column (j + shift) mod S.
double shifted_distance(const PlaceDescriptor& query, const PlaceDescriptor& map, const Eigen::VectorXd& query_norms,
                        const Eigen::VectorXd& map_norms, int shift) {
  const auto sectors = static_cast<int>(query.cells.cols());
  double sum = 0;
  int columns = 0;
  for (int j = 0; j < sectors; ++j) {
    const int k = (j + shift) % sectors;
    if (query_norms[j] == 0 || map_norms[k] == 0) continue;
    sum += 1.0 - query.cells.col(j).dot(map.cells.col(k)) / (query_norms[j] * map_norms[k]);
    ++columns;
  }
  return columns > 0 ? sum / columns : 1.0;
}

}  // namespace

std::vector<DescriptorMatch> best_alignments(const PlaceDescriptor& query, const PlaceDescriptor& map, int count,
                                             int min_separation) {
  const auto sectors = static_cast<int>(query.cells.cols());
  std::vector<DescriptorMatch> all;
  if (sectors == 0 || map.cells.cols() != sectors || map.cells.rows() != query.cells.rows()) return all;
  const Eigen::VectorXd qn = query.cells.colwise().norm();
  const Eigen::VectorXd mn = map.cells.colwise().norm();
  all.reserve(static_cast<size_t>(sectors));
  for (int s = 0; s < sectors; ++s) {
    all.push_back({shifted_distance(query, map, qn, mn, s), s, 2 * std::numbers::pi * s / sectors});
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const DescriptorMatch& a, const DescriptorMatch& b) { return a.distance < b.distance; });
  std::vector<DescriptorMatch> out;
  for (const DescriptorMatch& m : all) {
    if (static_cast<int>(out.size()) == count) break;
    const bool near_taken = std::any_of(out.begin(), out.end(), [&](const DescriptorMatch& o) {
      const int d = std::abs(o.shift - m.shift);
      return std::min(d, sectors - d) < min_separation;
    });
    if (!near_taken) out.push_back(m);
  }
  return out;
}

}  // namespace slict::loop
