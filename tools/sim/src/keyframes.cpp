#include "slict/sim/keyframes.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "slict/sim/random.hpp"

namespace slict::sim {

Trajectory standing_trajectory(const Pose& T_world_body, Time origin) {
  // R = Rz(yaw) Ry(pitch) Rx(roll), pitch in [-pi/2, pi/2] (trajectory.hpp).
  const Eigen::Matrix3d R = T_world_body.R();
  const Eigen::Vector3d ypr(std::atan2(R(1, 0), R(0, 0)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)),
                            std::atan2(R(2, 1), R(2, 2)));
  Eigen::Matrix<double, 6, 1> c;
  c << T_world_body.p, ypr;
  constexpr int kControls = 8;  // the spline is defined over [t0 + 5 h, t0 + 8 h] and clamped outside
  Trajectory::Spline::Control control(6, kControls);
  for (int i = 0; i < kControls; ++i) control.col(i) = c;
  return Trajectory(origin, Trajectory::Spline(-5.0, 1.0, control));
}

PointCloud standing_scan(const World& world, const SimLidarOptions& lidar, const Pose& T_world_body, Time stamp,
                         uint64_t seed) {
  SimLidarOptions options = lidar;
  options.time_offset = Duration();
  options.phase = Duration();
  const Trajectory standing = standing_trajectory(T_world_body, stamp);
  SimSweep sweep = simulate_sweep(world, standing, options, 0, stamp, 0, seed);
  const Eigen::Matrix3f R = options.T_body_lidar.R().cast<float>();
  const Eigen::Vector3f t = options.T_body_lidar.p.cast<float>();
  for (Point& p : sweep.cloud.points) {
    const Eigen::Vector3f b = R * p.xyz() + t;
    p.x = b.x();
    p.y = b.y();
    p.z = b.z();
  }
  sweep.cloud.frame_id = "body";
  return std::move(sweep.cloud);
}

Keyframe true_keyframe(const Simulation& sim, size_t lidar, int64_t index, uint64_t id) {
  const SimLidarOptions& options = sim.scenario().sensors.lidars.at(lidar);
  SimSweep sweep = sim.sweep(lidar, index);
  const Pose T_world_start = sim.trajectory().pose(sweep.start_true);
  const Pose T_start_world = T_world_start.inverse();
  for (Point& p : sweep.cloud.points) {
    // The point's true time is the sweep start plus its offset (cloud stamps are in the lidar clock).
    const Time t = sweep.start_true + Duration::nanoseconds(p.dt_ns);
    const Pose T_start_lidar = T_start_world * sim.trajectory().pose(t) * options.T_body_lidar;
    const Eigen::Vector3d b = T_start_lidar * p.xyz_d();
    p.x = static_cast<float>(b.x());
    p.y = static_cast<float>(b.y());
    p.z = static_cast<float>(b.z());
  }
  sweep.cloud.stamp = sweep.start_true;
  sweep.cloud.frame_id = "body";
  Keyframe kf;
  kf.id = id;
  kf.stamp = sweep.start_true;
  kf.T_world_body = T_world_start;
  kf.cloud_body = std::make_shared<const PointCloud>(std::move(sweep.cloud));
  return kf;
}

std::vector<Keyframe> true_keyframes(const Simulation& sim, double spacing) {
  std::vector<Keyframe> out;
  const int64_t sweeps = sim.sweep_count(0);
  const SimLidarOptions& lidar = sim.scenario().sensors.lidars.at(0);
  for (int64_t i = 0; i < sweeps; ++i) {
    const Pose T = sim.trajectory().pose(sweep_start(lidar, sim.start(), i));
    if (!out.empty() && (T.p - out.back().T_world_body.p).norm() < spacing) continue;
    out.push_back(true_keyframe(sim, 0, i, out.size()));
  }
  return out;
}

namespace {

/// Yaw uniform, roll and pitch within +-tilt_deg.
Eigen::Quaterniond random_attitude(SequenceRng& rng, double tilt_deg) {
  const double tilt = tilt_deg * std::numbers::pi / 180.0;
  const double yaw = rng.uniform(-std::numbers::pi, std::numbers::pi);
  const double pitch = rng.uniform(-tilt, tilt);
  const double roll = rng.uniform(-tilt, tilt);
  return quaternion_from_ypr(yaw, pitch, roll);
}

bool clear_of_surfaces(const World& world, const Eigen::Vector3d& p, double clearance) {
  return !world.inside(p) && world.distance(p, clearance) >= clearance;
}

constexpr int kDrawsPerPose = 1000;

}  // namespace

std::vector<Pose> starts_near(const World& world, const std::vector<Keyframe>& keyframes, double offset,
                              const StartPoseOptions& options) {
  std::vector<Pose> out;
  if (keyframes.empty()) return out;
  SequenceRng rng(options.seed, Stream::kStartPoses);
  for (int draws = 0; out.size() < options.count && draws < kDrawsPerPose * static_cast<int>(options.count); ++draws) {
    const auto k = std::min(keyframes.size() - 1, static_cast<size_t>(rng.uniform() * static_cast<double>(keyframes.size())));
    const Eigen::Vector3d& c = keyframes[k].T_world_body.p;
    const double r = offset * std::sqrt(rng.uniform());
    const double a = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const double above = c.z() - world.ground_height(c.x(), c.y());
    Eigen::Vector3d p(c.x() + r * std::cos(a), c.y() + r * std::sin(a), 0.0);
    p.z() = world.ground_height(p.x(), p.y()) + above;
    const Eigen::Quaterniond q = random_attitude(rng, options.tilt_deg);
    if (clear_of_surfaces(world, p, options.clearance)) out.emplace_back(q, p);
  }
  return out;
}

std::vector<Pose> starts_away(const World& world, const std::vector<Keyframe>& keyframes,
                              const Eigen::AlignedBox2d& region, double min_distance, double height,
                              const StartPoseOptions& options) {
  std::vector<Pose> out;
  SequenceRng rng(options.seed, Stream::kStartPoses);
  for (int draws = 0; out.size() < options.count && draws < kDrawsPerPose * static_cast<int>(options.count); ++draws) {
    const double x = rng.uniform(region.min().x(), region.max().x());
    const double y = rng.uniform(region.min().y(), region.max().y());
    const Eigen::Vector3d p(x, y, world.ground_height(x, y) + height);
    const Eigen::Quaterniond q = random_attitude(rng, options.tilt_deg);
    const bool far = std::all_of(keyframes.begin(), keyframes.end(), [&](const Keyframe& kf) {
      return (kf.T_world_body.p.head<2>() - p.head<2>()).norm() >= min_distance;
    });
    if (far && clear_of_surfaces(world, p, options.clearance)) out.emplace_back(q, p);
  }
  return out;
}

}  // namespace slict::sim
