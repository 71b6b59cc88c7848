#include "point_selection.hpp"

#include <algorithm>
#include <cmath>

#include <tsl/robin_map.h>

namespace slict::odometry {
namespace {

uint64_t voxel_hash(const Eigen::Vector3d& p, double voxel) {
  const auto q = [voxel](double v) { return static_cast<uint64_t>(static_cast<int64_t>(std::floor(v / voxel)) + (1 << 20)) & 0x1FFFFF; };
  return (q(p.x()) << 42) | (q(p.y()) << 21) | q(p.z());
}

/// The packed key's low bits are z alone: mix them before robin_map takes the low bits.
struct MixHash {
  size_t operator()(uint64_t k) const {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return static_cast<size_t>(k);
  }
};

}  // namespace

std::vector<FactorPoint> select_factor_points(const PointCloud& cloud, const std::vector<Time>& state_times,
                                              uint64_t first_state, const EstimatorOptions& options) {
  std::vector<FactorPoint> out;
  if (state_times.size() < 2) return out;
  const double voxel = options.downsample_voxel;
  tsl::robin_map<uint64_t, std::pair<size_t, double>, MixHash> best;  // voxel -> (point index, distance to centre)
  best.reserve(cloud.size() / 8 + 16);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.points[i].xyz_d();
    const double r = p.norm();
    if (!std::isfinite(r) || r < options.min_point_range) continue;
    const Eigen::Vector3d centre = ((p / voxel).array().floor() + 0.5).matrix() * voxel;
    const double d = (p - centre).squaredNorm();
    auto [it, inserted] = best.try_emplace(voxel_hash(p, voxel), i, d);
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
