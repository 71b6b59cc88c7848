#pragma once
// Synthetic multi-lidar + IMU streams for the synchroniser tests. A lidar point's coordinates in its own
// frame are a known function of its body-clock time, f(t), so an emitted point can be checked for both
// its extrinsic and its time: T_body_lidar^-1 p_body must equal f(t_start + dt_ns).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/odometry/sync.hpp"

namespace slict::test {

inline Time base_time() { return Time::from_ns(1'700'000'000'000'000'000); }

/// f(t): ~7 m from the lidar, moving at up to 10 m/s, so 10 us of time error is 0.1 mm.
inline Eigen::Vector3d lidar_point_at(Time t_body, size_t lidar) {
  const double s = (t_body - base_time()).seconds();
  const double l = static_cast<double>(lidar);
  return {5.0 + std::cos(10.0 * s + l), 5.0 + std::sin(10.0 * s + l), 1.0 + 0.5 * std::sin(3.0 * s)};
}

struct LidarSpec {
  Duration period;
  Duration first_stamp;   // lidar-clock stamp of scan 0, after base_time()
  Duration time_offset;   // body = lidar clock + time_offset
  Pose T_body_lidar;
  size_t points_per_scan = 0;
  Duration until;         // scans while the lidar-clock stamp is before base_time() + until
};

struct Message {
  Time arrival;
  bool is_lidar = false;
  size_t lidar = 0;
  size_t scan = 0;
  PointCloud cloud;
  ImuSample imu;
};

inline PointCloud make_scan(const LidarSpec& spec, size_t lidar, size_t k) {
  PointCloud cloud;
  cloud.stamp = base_time() + spec.first_stamp + spec.period * static_cast<int64_t>(k);
  cloud.frame_id = "lidar" + std::to_string(lidar);
  for (size_t i = 0; i < spec.points_per_scan; ++i) {
    Point p;
    p.dt_ns = static_cast<int32_t>(spec.period.ns() * static_cast<int64_t>(i) / static_cast<int64_t>(spec.points_per_scan));
    const Time t_body = cloud.stamp + spec.time_offset + Duration::nanoseconds(p.dt_ns);
    const Eigen::Vector3d f = lidar_point_at(t_body, lidar);
    p.x = static_cast<float>(f.x());
    p.y = static_cast<float>(f.y());
    p.z = static_cast<float>(f.z());
    p.intensity = static_cast<float>(k);
    p.ring = static_cast<uint16_t>(i % 16);
    cloud.points.push_back(p);
  }
  return cloud;
}

/// Every scan of every lidar (arriving 5 ms after its sweep ends, body clock) and IMU samples every
/// `imu_period` from base - 100 ms to base + imu_until (arriving 1 ms after their stamp), by arrival.
inline std::vector<Message> make_messages(const std::vector<LidarSpec>& lidars, Duration imu_period, Duration imu_until) {
  std::vector<Message> out;
  for (size_t l = 0; l < lidars.size(); ++l) {
    for (size_t k = 0;; ++k) {
      const Duration stamp = lidars[l].first_stamp + lidars[l].period * static_cast<int64_t>(k);
      if (stamp >= lidars[l].until) break;
      Message m;
      m.is_lidar = true;
      m.lidar = l;
      m.scan = k;
      m.cloud = make_scan(lidars[l], l, k);
      m.arrival = m.cloud.stamp + lidars[l].time_offset + lidars[l].period + Duration::milliseconds(5);
      out.push_back(std::move(m));
    }
  }
  for (Time t = base_time() - Duration::milliseconds(100); t <= base_time() + imu_until; t += imu_period) {
    Message m;
    m.imu.stamp = t;
    m.imu.gyro = Eigen::Vector3d(0.1, 0.2, (t - base_time()).seconds());
    m.imu.accel = Eigen::Vector3d(0.0, 0.0, 9.81);
    m.arrival = t + Duration::milliseconds(1);
    out.push_back(std::move(m));
  }
  std::stable_sort(out.begin(), out.end(), [](const Message& a, const Message& b) { return a.arrival < b.arrival; });
  return out;
}

/// Feeds the messages in order, collecting bundles as they become ready, then finishes.
/// `after_each` (if given) is called after every message with the synchroniser and the bundles so far.
template <class AfterEach>
std::vector<odometry::ScanBundle> run_sync(odometry::Synchronizer& sync, const std::vector<Message>& messages,
                                           AfterEach after_each) {
  std::vector<odometry::ScanBundle> bundles;
  for (const Message& m : messages) {
    if (m.is_lidar) {
      if (!sync.add_lidar(m.lidar, m.cloud).ok()) return {};
    } else {
      sync.add_imu(m.imu);
    }
    while (auto b = sync.next_bundle()) bundles.push_back(std::move(*b));
    after_each(sync, m, bundles);
  }
  sync.finish();
  while (auto b = sync.next_bundle()) bundles.push_back(std::move(*b));
  return bundles;
}

inline std::vector<odometry::ScanBundle> run_sync(odometry::Synchronizer& sync, const std::vector<Message>& messages) {
  return run_sync(sync, messages, [](const odometry::Synchronizer&, const Message&, const auto&) {});
}

/// Body-clock times of every generated point of `lidar` in [from, to).
inline size_t points_in(const std::vector<Message>& messages, const std::vector<LidarSpec>& specs, size_t lidar,
                        Time from, Time to) {
  size_t n = 0;
  for (const Message& m : messages) {
    if (!m.is_lidar || m.lidar != lidar) continue;
    for (size_t i = 0; i < m.cloud.size(); ++i) {
      const Time t = m.cloud.point_time(i) + specs[lidar].time_offset;
      if (t >= from && t < to) ++n;
    }
  }
  return n;
}

}  // namespace slict::test
