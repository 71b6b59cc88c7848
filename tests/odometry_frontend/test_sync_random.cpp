// The synchroniser under random abuse (reordering, duplicates, drops, bogus stamps, NaN points, IMU gaps):
// it never crashes, every bundle is well formed, and every received point is accounted for exactly once.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "slict/odometry/sync.hpp"
#include "sync_fixture.hpp"

namespace slict::odometry {
namespace {

using test::base_time;
using test::LidarSpec;
using test::Message;

std::vector<Message> abuse(std::vector<Message> ms, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Message> out;
  for (Message& m : ms) {
    const double r = u(rng);
    if (r < 0.05) continue;  // dropped
    if (m.is_lidar && u(rng) < 0.05) m.cloud.points[0].y = std::nanf("");
    if (m.is_lidar && u(rng) < 0.02) m.cloud.stamp += Duration::seconds(500.0 * u(rng) + 2.0);  // bogus future
    if (!m.is_lidar && u(rng) < 0.01) m.imu.stamp += Duration::seconds(-3.0 * u(rng));        // bogus past
    m.arrival += Duration::milliseconds(static_cast<int64_t>(300.0 * u(rng) * u(rng) * u(rng)));  // delays
    out.push_back(m);
    if (r > 0.97) out.push_back(m);  // duplicated
  }
  std::stable_sort(out.begin(), out.end(), [](const Message& a, const Message& b) { return a.arrival < b.arrival; });
  return out;
}

void expect_well_formed(const std::vector<ScanBundle>& bundles, size_t lidars) {
  for (size_t k = 0; k < bundles.size(); ++k) {
    const ScanBundle& b = bundles[k];
    ASSERT_EQ(b.index, k);
    ASSERT_LT(b.t_start, b.t_end);
    if (k > 0) {
      ASSERT_GE(b.t_start, bundles[k - 1].t_end);
    }
    ASSERT_EQ(b.points_body.stamp, b.t_start);
    ASSERT_EQ(b.lidars.size(), lidars);
    size_t sum = 0;
    for (const LidarContribution& c : b.lidars) sum += c.points;
    ASSERT_EQ(sum, b.points_body.size());
    for (size_t i = 0; i < b.points_body.size(); ++i) {
      const Point& p = b.points_body.points[i];
      ASSERT_GE(p.dt_ns, 0);
      ASSERT_LT(Duration::nanoseconds(p.dt_ns), b.t_end - b.t_start);
      ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
      if (i > 0) {
        ASSERT_LE(b.points_body.points[i - 1].dt_ns, p.dt_ns);
      }
    }
    for (size_t i = 1; i < b.imu.size(); ++i) ASSERT_LT(b.imu[i - 1].stamp, b.imu[i].stamp);
    if (b.imu_covers_window) {
      ASSERT_LE(b.imu.front().stamp, b.t_start);
      ASSERT_GE(b.imu.back().stamp, b.t_end);
    }
  }
}

TEST(SyncRandom, EveryPointIsAccountedForAndBundlesAreWellFormed) {
  std::vector<LidarSpec> specs(2);
  specs[0] = {Duration::milliseconds(100), Duration(), Duration::milliseconds(3), Pose(), 120, Duration::seconds(6.0)};
  specs[1] = {Duration::milliseconds(50), Duration::milliseconds(13), Duration::milliseconds(-7), Pose(), 40,
              Duration::seconds(6.1)};
  const std::vector<Message> clean = test::make_messages(specs, Duration::milliseconds(5), Duration::seconds(6.2));
  uint64_t duplicates = 0, early = 0, incomplete = 0, late = 0, expired_imu = 0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    std::mt19937 rng(seed);
    const std::vector<Message> ms = abuse(clean, rng);
    SyncOptions o;
    o.lidars.resize(2);
    o.lidars[0].time_offset = specs[0].time_offset;
    o.lidars[1].time_offset = specs[1].time_offset;
    o.lidars[1].sweep_period = specs[1].period;
    o.max_lead = Duration::seconds(1.0);
    o.buffer_duration = Duration::seconds(1.0);  // short, so expiry happens too
    auto sync = Synchronizer::create(o);
    ASSERT_TRUE(sync.ok());
    const std::vector<ScanBundle> bundles = test::run_sync(*sync, ms);
    SCOPED_TRACE("seed " + std::to_string(seed) + "\n" + sync->statistics().to_string());
    ASSERT_GT(bundles.size(), 30u);
    expect_well_formed(bundles, 2);

    const SyncStatistics& st = sync->statistics();
    uint64_t received = 0, accounted = 0;
    for (const LidarSyncStatistics& l : st.lidars) {
      received += l.points_received;
      accounted += l.points_emitted + l.points_rejected + l.points_late + l.points_between_windows +
                   l.points_expired + l.points_invalid;
    }
    EXPECT_EQ(received, accounted + sync->buffered_points());
    size_t emitted = 0;
    for (const ScanBundle& b : bundles) emitted += b.points_body.size();
    EXPECT_EQ(emitted, st.lidars[0].points_emitted + st.lidars[1].points_emitted);
    const ImuSyncStatistics& imu = st.imu;
    EXPECT_EQ(imu.received, imu.accepted + imu.duplicate + imu.late + imu.early + imu.invalid);
    duplicates += st.lidars[0].scans_duplicate + st.lidars[1].scans_duplicate + imu.duplicate;
    early += st.lidars[0].scans_early + st.lidars[1].scans_early;
    late += st.lidars[0].points_late + st.lidars[1].points_late + imu.late;
    incomplete += st.bundles_incomplete;
    expired_imu += imu.expired;
  }
  // The abuse really exercised every path.
  EXPECT_GT(duplicates, 0u);
  EXPECT_GT(early, 0u);
  EXPECT_GT(late, 0u);
  EXPECT_GT(incomplete, 0u);
  EXPECT_GT(expired_imu, 0u);
}

TEST(SyncRandom, ExtremeStampsAreCountedNotOverflowed) {
  SyncOptions o;
  auto sync = Synchronizer::create(o);
  ASSERT_TRUE(sync.ok());
  PointCloud cloud;
  cloud.points.resize(3);
  cloud.stamp = Time::from_ns(INT64_MAX - 5);
  EXPECT_TRUE(sync->add_lidar(0, cloud).ok());
  cloud.stamp = Time::from_ns(INT64_MIN + 5);
  EXPECT_TRUE(sync->add_lidar(0, cloud).ok());
  ImuSample s;
  s.stamp = Time::from_ns(INT64_MAX);
  sync->add_imu(s);
  EXPECT_EQ(sync->statistics().lidars[0].scans_invalid, 2u);
  EXPECT_EQ(sync->statistics().lidars[0].points_rejected, 6u);
  EXPECT_EQ(sync->statistics().imu.invalid, 1u);
  sync->finish();
  EXPECT_FALSE(sync->next_bundle().has_value());
}

}  // namespace
}  // namespace slict::odometry
