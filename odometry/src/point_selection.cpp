#include "point_selection.hpp"

#include <algorithm>
#include <cmath>

#include <tsl/robin_map.h>

#include "slict/interfaces/voxel_hash.hpp"

namespace slict::odometry {

std::vector<FactorPoint> select_factor_points(const PointCloud& cloud, const std::vector<Time>& state_times,
                                              uint64_t first_state, const EstimatorOptions& options) {
  std::vector<FactorPoint> out;
  if (state_times.size() < 2) return out;
  const double voxel = options.downsample_voxel, inv_voxel = 1.0 / voxel;
  tsl::robin_map<uint64_t, std::pair<size_t, double>, VoxelKeyHash> best;  // voxel -> (point index, distance to centre)
  best.reserve(cloud.size() / 8 + 16);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.points[i].xyz_d();
    const double r = p.norm();
    if (!std::isfinite(r) || r < options.min_point_range) continue;
    const Eigen::Vector3d centre = ((p * inv_voxel).array().floor() + 0.5).matrix() * voxel;
    const double d = (p - centre).squaredNorm();
    auto [it, inserted] = best.try_emplace(voxel_key(p, inv_voxel), i, d);
    if (!inserted && d < it->second.second) it.value() = {i, d};
  }
  std::vector<size_t> picked;
  picked.reserve(best.size());
  for (const auto& kv : best) picked.push_back(kv.second.first);
  std::sort(picked.begin(), picked.end());  // time order, deterministic
  const size_t cap = static_cast<size_t>(options.max_points_per_scan);
  const double stride = picked.size() > cap ? static_cast<double>(picked.size()) / static_cast<double>(cap) : 1.0;
  for (double k = 0; k < static_cast<double>(picked.size()); k += stride) {
    const Point& pt = cloud.points[picked[static_cast<size_t>(k)]];
    FactorPoint f;
    f.f_body = pt.xyz_d();
    f.range = f.f_body.norm();
    f.t = cloud.stamp + Duration::nanoseconds(pt.dt_ns);
    size_t seg = 0;
    while (seg + 2 < state_times.size() && f.t >= state_times[seg + 1]) ++seg;
    const double span = static_cast<double>((state_times[seg + 1] - state_times[seg]).ns());
    f.s = std::clamp(static_cast<double>((f.t - state_times[seg]).ns()) / span, 0.0, 1.0);
    f.state = first_state + seg;
    out.push_back(f);
  }
  return out;
}

}  // namespace slict::odometry
