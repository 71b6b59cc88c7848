// Synchronisation (sync.hpp): two lidars with different extrinsics, time offsets and rates plus an IMU,
// in order and with duplicated, reordered, late and early messages, a lidar that stops and IMU gaps.
#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "slict/odometry/sync.hpp"
#include "sync_fixture.hpp"

namespace slict::odometry {
namespace {

using test::base_time;
using test::LidarSpec;
using test::Message;

Pose pose(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& p) {
  return Pose(Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized())), p);
}

// Lidar 0 (primary): 10 Hz, +3 ms offset, 1000 points. Lidar 1: 20 Hz, -7 ms, 300 points, starts 13 ms later.
std::vector<LidarSpec> two_lidars() {
  LidarSpec primary{Duration::milliseconds(100), Duration(), Duration::milliseconds(3),
                    pose(0.17, Eigen::Vector3d::UnitZ(), {0.1, 0.0, 0.2}), 1000, Duration::milliseconds(2000)};
  LidarSpec secondary{Duration::milliseconds(50), Duration::milliseconds(13), Duration::milliseconds(-7),
                      pose(2.1, Eigen::Vector3d(1, 1, 0), {-0.5, 0.3, 0.1}), 300, Duration::milliseconds(2150)};
  return {primary, secondary};
}

SyncOptions options_for(const std::vector<LidarSpec>& specs) {
  SyncOptions o;
  o.lidars.resize(specs.size());
  for (size_t i = 0; i < specs.size(); ++i) {
    o.lidars[i].T_body_lidar = specs[i].T_body_lidar;
    o.lidars[i].time_offset = specs[i].time_offset;
    o.lidars[i].sweep_period = specs[i].period;
  }
  o.primary_lidar = 0;
  o.window_period = specs[0].period;
  return o;
}

Synchronizer make_sync(const SyncOptions& o) {
  auto s = Synchronizer::create(o);
  EXPECT_TRUE(s.ok()) << s.error().to_string();
  return std::move(s).value();
}

// Expected window k: [base + 3 ms + 100 k ms, base + 3 ms + 100 (k+1) ms).
Time window_end(size_t k) { return base_time() + Duration::milliseconds(3 + 100 * static_cast<int64_t>(k + 1)); }

// Every point inside its bundle, sorted, with the right extrinsic and time (via f(t)).
void expect_points_consistent(const ScanBundle& b, const std::vector<LidarSpec>& specs) {
  const PointCloud& c = b.points_body;
  ASSERT_EQ(c.stamp, b.t_start);
  size_t per_lidar[2] = {0, 0};
  for (size_t i = 0; i < c.size(); ++i) {
    const Point& p = c.points[i];
    ASSERT_LT(p.lidar_id, specs.size());
    ++per_lidar[p.lidar_id];
    const Time t = c.point_time(i);
    ASSERT_GE(t, b.t_start);
    ASSERT_LT(t, b.t_end);
    if (i > 0) {
      ASSERT_LE(c.points[i - 1].dt_ns, p.dt_ns);
    }
    const Eigen::Vector3d p_lidar = specs[p.lidar_id].T_body_lidar.inverse() * p.xyz_d();
    ASSERT_LT((p_lidar - test::lidar_point_at(t, p.lidar_id)).norm(), 1e-4) << "point " << i << " of bundle " << b.index;
  }
  for (size_t l = 0; l < specs.size(); ++l) EXPECT_EQ(b.lidars[l].points, per_lidar[l]);
}

// The IMU samples bracket the window minimally: one at or before the start, one at or after the end.
void expect_imu_brackets(const ScanBundle& b) {
  ASSERT_GE(b.imu.size(), 2u);
  EXPECT_LE(b.imu.front().stamp, b.t_start);
  EXPECT_GT(b.imu[1].stamp, b.t_start);
  EXPECT_GE(b.imu.back().stamp, b.t_end);
  EXPECT_LT(b.imu[b.imu.size() - 2].stamp, b.t_end);
  for (size_t i = 1; i < b.imu.size(); ++i) EXPECT_LT(b.imu[i - 1].stamp, b.imu[i].stamp);
  EXPECT_TRUE(b.imu_covers_window);
}

class SyncTwoLidars : public ::testing::TestWithParam<double> {};

TEST_P(SyncTwoLidars, BundlesHoldEveryPointOnceInTheBodyFrame) {
  const double imu_rate = GetParam();
  const std::vector<LidarSpec> specs = two_lidars();
  const std::vector<Message> messages =
      test::make_messages(specs, Duration::seconds(1.0 / imu_rate), Duration::milliseconds(2300));
  SyncOptions o = options_for(specs);
  o.imu_max_gap = Duration::milliseconds(150);
  Synchronizer sync = make_sync(o);
  const std::vector<ScanBundle> bundles = test::run_sync(sync, messages);

  ASSERT_EQ(bundles.size(), 20u);
  for (size_t k = 0; k < bundles.size(); ++k) {
    const ScanBundle& b = bundles[k];
    EXPECT_EQ(b.index, k);
    EXPECT_EQ(b.t_end, window_end(k));
    EXPECT_EQ(b.t_start, window_end(k) - Duration::milliseconds(100));
    EXPECT_TRUE(b.complete()) << "bundle " << k;
    EXPECT_FALSE(b.imu_gap);
    expect_points_consistent(b, specs);
    expect_imu_brackets(b);
    EXPECT_EQ(b.lidars[0].points, 1000u);  // one primary sweep per window
  }
  // Every generated point in [first start, last end) is emitted exactly once.
  const Time from = bundles.front().t_start;
  const Time to = bundles.back().t_end;
  const SyncStatistics& st = sync.statistics();
  for (size_t l = 0; l < 2; ++l) {
    size_t emitted = 0;
    for (const ScanBundle& b : bundles) emitted += b.lidars[l].points;
    EXPECT_EQ(emitted, test::points_in(messages, specs, l, from, to)) << "lidar " << l;
    EXPECT_EQ(st.lidars[l].points_emitted, emitted);
    EXPECT_EQ(st.lidars[l].scans_duplicate + st.lidars[l].scans_out_of_order + st.lidars[l].scans_late +
                  st.lidars[l].scans_early + st.lidars[l].bundles_missed,
              0u);
  }
  EXPECT_EQ(st.bundles_emitted, 20u);
  EXPECT_EQ(st.bundles_imu_gap + st.bundles_imu_uncovered + st.bundles_incomplete, 0u);
  EXPECT_EQ(st.imu.duplicate + st.imu.out_of_order + st.imu.late + st.imu.early + st.imu.gaps, 0u);
}

INSTANTIATE_TEST_SUITE_P(ImuRates, SyncTwoLidars, ::testing::Values(10.0, 400.0));

TEST(Sync, BundlesAreEmittedAsSoonAsTheDataIsThere) {
  const std::vector<LidarSpec> specs = two_lidars();
  const std::vector<Message> messages = test::make_messages(specs, Duration::microseconds(2500), Duration::milliseconds(2300));
  Synchronizer sync = make_sync(options_for(specs));
  // Bundle k is complete once the primary's scan k and lidar 1's scan covering its end have arrived, each
  // 5 ms after its sweep: no bundle waits for a timeout.
  size_t seen = 0;
  const auto bundles =
      test::run_sync(sync, messages, [&](const Synchronizer& s, const Message& m, const std::vector<ScanBundle>& out) {
        for (; seen < out.size(); ++seen) {
          EXPECT_LE(m.arrival - out[seen].t_end, Duration::milliseconds(10)) << "bundle " << seen;
        }
        EXPECT_LE(s.pending_bundles(), 1u);
      });
  EXPECT_EQ(seen, 20u);
  EXPECT_EQ(bundles.size(), 20u);
}

// A multiset view of a bundle's points, to compare runs whose arrival orders differ.
std::vector<std::tuple<int32_t, uint8_t, float, float>> point_keys(const ScanBundle& b) {
  std::vector<std::tuple<int32_t, uint8_t, float, float>> keys;
  for (const Point& p : b.points_body.points) keys.emplace_back(p.dt_ns, p.lidar_id, p.x, p.intensity);
  std::sort(keys.begin(), keys.end());
  return keys;
}

size_t find_lidar(const std::vector<Message>& ms, size_t lidar, size_t scan) {
  for (size_t i = 0; i < ms.size(); ++i) {
    if (ms[i].is_lidar && ms[i].lidar == lidar && ms[i].scan == scan) return i;
  }
  return ms.size();
}

// A spinning lidar's scan comes ring by ring (KITTI's HDL-64E: 64 rings of increasing azimuth time), and
// several rings fire at the same instant: the bundle holds the points in time order, and points of one
// instant in the order they came (what a stable sort by time gives).
TEST(Sync, RingOrderedScansComeOutInTimeOrderWithTiesInArrivalOrder) {
  const LidarSpec spec{Duration::milliseconds(100), Duration(), Duration(), Pose(), 6000, Duration::milliseconds(800)};
  std::vector<Message> messages = test::make_messages({spec}, Duration::microseconds(2500), Duration::milliseconds(1000));
  std::vector<std::vector<Point>> expected;  // per scan
  for (Message& m : messages) {
    if (!m.is_lidar) continue;
    std::vector<Point>& pts = m.cloud.points;
    for (size_t i = 0; i < pts.size(); ++i) pts[i].dt_ns = pts[i - i % 4].dt_ns;  // 4 rings per instant
    std::stable_sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return a.ring < b.ring; });
    std::vector<Point> sorted = pts;
    std::stable_sort(sorted.begin(), sorted.end(), [](const Point& a, const Point& b) { return a.dt_ns < b.dt_ns; });
    expected.push_back(std::move(sorted));
  }
  SyncOptions o = options_for({spec});
  Synchronizer sync = make_sync(o);
  const auto bundles = test::run_sync(sync, messages);
  ASSERT_EQ(bundles.size(), expected.size());
  for (size_t k = 0; k < bundles.size(); ++k) {
    const std::vector<Point>& got = bundles[k].points_body.points;
    ASSERT_EQ(got.size(), expected[k].size()) << "scan " << k;
    ASSERT_EQ(bundles[k].t_start, base_time() + spec.period * static_cast<int64_t>(k));
    for (size_t i = 0; i < got.size(); ++i) {
      const Point& e = expected[k][i];
      ASSERT_EQ(got[i].dt_ns, e.dt_ns) << "scan " << k << " point " << i;
      ASSERT_EQ(got[i].ring, e.ring) << "scan " << k << " point " << i;
      ASSERT_EQ(got[i].x, e.x) << "scan " << k << " point " << i;
      ASSERT_EQ(got[i].y, e.y) << "scan " << k << " point " << i;
    }
  }
}

TEST(Sync, DuplicatedReorderedAndLateMessagesAreHandledAndCounted) {
  const std::vector<LidarSpec> specs = two_lidars();
  const std::vector<Message> clean = test::make_messages(specs, Duration::microseconds(2500), Duration::milliseconds(2300));
  Synchronizer reference_sync = make_sync(options_for(specs));
  const std::vector<ScanBundle> reference = test::run_sync(reference_sync, clean);

  std::vector<Message> ms = clean;
  // Swap the arrival of lidar 1's scans 10 and 11 (scan 10 arrives 50 ms late, before its window is due).
  std::swap(ms[find_lidar(ms, 1, 10)], ms[find_lidar(ms, 1, 11)]);
  // Reverse the arrival of five IMU samples inside one window.
  {
    std::vector<size_t> imu_idx;
    for (size_t i = 0; i < ms.size(); ++i) {
      const Time t = ms[i].imu.stamp;
      if (!ms[i].is_lidar && t >= base_time() + Duration::milliseconds(20) && t <= base_time() + Duration::milliseconds(30)) {
        imu_idx.push_back(i);
      }
    }
    ASSERT_EQ(imu_idx.size(), 5u);
    for (size_t a = 0, b = imu_idx.size() - 1; a < b; ++a, --b) std::swap(ms[imu_idx[a]], ms[imu_idx[b]]);
  }
  // Duplicates: lidar 1 scans 5 and 17, primary scan 8, and ten IMU samples, each re-sent right after.
  const auto duplicate_after = [&](size_t i) { ms.insert(ms.begin() + static_cast<std::ptrdiff_t>(i) + 1, ms[i]); };
  duplicate_after(find_lidar(ms, 1, 5));
  duplicate_after(find_lidar(ms, 1, 17));
  duplicate_after(find_lidar(ms, 0, 8));
  for (size_t n = 0, i = 300; n < 10; ++i) {
    if (!ms[i].is_lidar) {
      duplicate_after(i);
      ++i;
      ++n;
    }
  }
  // Late: lidar 1's scan 25 ([1.256, 1.306) s) arrives 400 ms late, after its windows were emitted.
  const size_t late_at = find_lidar(ms, 1, 25);
  Message late = ms[late_at];
  ms.erase(ms.begin() + static_cast<std::ptrdiff_t>(late_at));
  const Time late_arrival = late.arrival + Duration::milliseconds(400);
  const auto pos = std::find_if(ms.begin(), ms.end(), [&](const Message& m) { return m.arrival > late_arrival; });
  ms.insert(pos, late);

  Synchronizer sync = make_sync(options_for(specs));
  const std::vector<ScanBundle> bundles = test::run_sync(sync, ms);
  ASSERT_EQ(bundles.size(), reference.size());
  const Time late_start = late.cloud.stamp + specs[1].time_offset;
  const Time late_end = late_start + specs[1].period;
  for (size_t k = 0; k < bundles.size(); ++k) {
    const ScanBundle& b = bundles[k];
    const ScanBundle& r = reference[k];
    EXPECT_EQ(b.t_start, r.t_start);
    EXPECT_EQ(b.t_end, r.t_end);
    expect_points_consistent(b, specs);
    ASSERT_EQ(b.imu.size(), r.imu.size()) << "bundle " << k;
    for (size_t i = 0; i < b.imu.size(); ++i) EXPECT_EQ(b.imu[i].stamp, r.imu[i].stamp);
    // The same points, except the late scan's.
    ScanBundle expected = r;
    std::erase_if(expected.points_body.points, [&](const Point& p) {
      const Time t = r.t_start + Duration::nanoseconds(p.dt_ns);
      return p.lidar_id == 1 && t >= late_start && t < late_end;
    });
    EXPECT_EQ(point_keys(b), point_keys(expected)) << "bundle " << k;
    // Only the window the late scan starts in times out waiting for it (its tail is within tolerance).
    const bool waits_for_late = b.t_start <= late_start && late_start < b.t_end;
    EXPECT_EQ(b.lidars[1].complete, !waits_for_late) << "bundle " << k;
  }
  const SyncStatistics& st = sync.statistics();
  EXPECT_EQ(st.lidars[1].scans_duplicate, 2u);
  EXPECT_EQ(st.lidars[0].scans_duplicate, 1u);
  EXPECT_EQ(st.lidars[1].scans_out_of_order, 2u);  // scan 10 after 11, and the late scan 25
  EXPECT_EQ(st.lidars[1].scans_late, 1u);
  EXPECT_EQ(st.lidars[1].points_late, 300u);
  EXPECT_EQ(st.lidars[1].bundles_missed, 1u);
  EXPECT_EQ(st.bundles_incomplete, 1u);
  EXPECT_EQ(st.imu.duplicate, 10u);
  EXPECT_EQ(st.imu.out_of_order, 4u);
  EXPECT_EQ(st.imu.late, 0u);
  EXPECT_EQ(st.bundles_imu_gap, 0u);
}

TEST(Sync, ALidarThatStopsDoesNotStallTheOthers) {
  std::vector<LidarSpec> specs = two_lidars();
  specs[1].until = Duration::milliseconds(1013);  // lidar 1's last scan: lidar clock [0.963, 1.013) s
  const std::vector<Message> messages = test::make_messages(specs, Duration::microseconds(2500), Duration::milliseconds(2300));
  SyncOptions o = options_for(specs);
  Synchronizer sync = make_sync(o);
  const std::vector<ScanBundle> bundles =
      test::run_sync(sync, messages, [&](const Synchronizer& s, const Message& m, const std::vector<ScanBundle>& out) {
        // Bounded wait: never more than max_latency / window_period + 1 bundles pending.
        EXPECT_LE(s.pending_bundles(), 3u);
        if (m.is_lidar && m.lidar == 0) {
          EXPECT_GE(out.size() + 3, m.scan + 1) << "after primary scan " << m.scan;
        }
      });
  ASSERT_EQ(bundles.size(), 20u);
  const Time covered_until = base_time() + Duration::milliseconds(1013 - 7);  // body clock
  size_t missed = 0;
  for (const ScanBundle& b : bundles) {
    const bool covered = b.t_end <= covered_until + o.scan_gap_tolerance;
    EXPECT_EQ(b.lidars[1].complete, covered) << "bundle " << b.index;
    EXPECT_EQ(b.lidars[0].points, 1000u);
    if (!covered) ++missed;
    if (b.t_start >= covered_until) {
      EXPECT_EQ(b.lidars[1].points, 0u);
    }
    expect_points_consistent(b, specs);
  }
  EXPECT_EQ(missed, 10u);
  EXPECT_EQ(sync.statistics().lidars[1].bundles_missed, missed);
  EXPECT_EQ(sync.statistics().bundles_incomplete, missed);
}

TEST(Sync, AfterAPauseOfThePrimaryLidarTheBundleCarriesTheImuAcrossIt) {
  std::vector<LidarSpec> specs = two_lidars();
  specs.resize(1);
  std::vector<Message> ms = test::make_messages(specs, Duration::microseconds(2500), Duration::milliseconds(2300));
  // The primary lidar sends nothing stamped in [0.8, 1.3) s (lidar clock): five scans withheld.
  const Time pause_from = base_time() + Duration::milliseconds(800), pause_to = base_time() + Duration::milliseconds(1300);
  std::erase_if(ms, [&](const Message& m) { return m.is_lidar && m.cloud.stamp >= pause_from && m.cloud.stamp < pause_to; });
  Synchronizer sync = make_sync(options_for(specs));
  const std::vector<ScanBundle> bundles = test::run_sync(sync, ms);
  size_t after_pause = 0;
  for (size_t i = 1; i < bundles.size(); ++i) {
    const ScanBundle& b = bundles[i];
    const Time previous_end = bundles[i - 1].t_end;
    // The IMU starts at or before the previous bundle's end (where the estimator's last state is), pause or not,
    // and has no step longer than its own period.
    ASSERT_FALSE(b.imu.empty()) << "bundle " << b.index;
    EXPECT_LE(b.imu.front().stamp, previous_end) << "bundle " << b.index;
    EXPECT_GE(b.imu.back().stamp, b.t_end) << "bundle " << b.index;
    EXPECT_FALSE(b.imu_gap) << "bundle " << b.index;
    if (b.t_start > previous_end) {
      ++after_pause;
      EXPECT_GT(b.imu.size(), 200u);  // 0.6 s of samples at 400 Hz
    }
  }
  EXPECT_EQ(after_pause, 1u);
}

TEST(Sync, ALidarThatNeverPublishesIsCountedInEveryBundle) {
  std::vector<LidarSpec> specs = two_lidars();
  std::vector<Message> messages = test::make_messages(specs, Duration::microseconds(2500), Duration::milliseconds(2300));
  std::erase_if(messages, [](const Message& m) { return m.is_lidar && m.lidar == 1; });
  Synchronizer sync = make_sync(options_for(specs));
  const std::vector<ScanBundle> bundles = test::run_sync(sync, messages);
  ASSERT_EQ(bundles.size(), 20u);
  for (const ScanBundle& b : bundles) {
    EXPECT_FALSE(b.lidars[1].complete);
    EXPECT_EQ(b.lidars[1].points, 0u);
  }
  EXPECT_EQ(sync.statistics().lidars[1].bundles_missed, 20u);
}

std::vector<Message> with_imu_gap(const std::vector<Message>& in) {
  std::vector<Message> out = in;
  std::erase_if(out, [](const Message& m) {
    return !m.is_lidar && m.imu.stamp > base_time() + Duration::milliseconds(1000) &&
           m.imu.stamp < base_time() + Duration::milliseconds(1300);
  });
  return out;
}

TEST(Sync, AnImuGapFlagsTheBundlesItTouches) {
  const std::vector<LidarSpec> specs = two_lidars();
  // All IMU data first (an offline reader ahead on the IMU): the flags depend only on the data.
  std::vector<Message> ms = with_imu_gap(test::make_messages(specs, Duration::microseconds(2500), Duration::milliseconds(2300)));
  std::stable_partition(ms.begin(), ms.end(), [](const Message& m) { return !m.is_lidar; });
  Synchronizer sync = make_sync(options_for(specs));
  const std::vector<ScanBundle> bundles = test::run_sync(sync, ms);
  ASSERT_EQ(bundles.size(), 20u);
  size_t flagged = 0;
  for (const ScanBundle& b : bundles) {
    // The step from the sample at 1.000 s to the one at 1.300 s lies in the IMU of windows ending 1.003 ..
    // 1.303 s.
    const bool touches = b.t_end > base_time() + Duration::milliseconds(1000) &&
                         b.t_start < base_time() + Duration::milliseconds(1300);
    EXPECT_EQ(b.imu_gap, touches) << "bundle " << b.index;
    EXPECT_TRUE(b.imu_covers_window);
    if (touches) {
      EXPECT_EQ(b.imu_longest_gap, Duration::milliseconds(300));
      ++flagged;
    }
  }
  EXPECT_EQ(flagged, 4u);
  EXPECT_EQ(sync.statistics().bundles_imu_gap, 4u);
  EXPECT_EQ(sync.statistics().imu.gaps, 1u);
  EXPECT_EQ(sync.statistics().imu.longest_gap, Duration::milliseconds(300));
}

TEST(Sync, AnImuGapInLiveOrderDoesNotStallAndIsFlagged) {
  const std::vector<LidarSpec> specs = two_lidars();
  const std::vector<Message> ms =
      with_imu_gap(test::make_messages(specs, Duration::microseconds(2500), Duration::milliseconds(2300)));
  Synchronizer sync = make_sync(options_for(specs));
  const std::vector<ScanBundle> bundles = test::run_sync(
      sync, ms, [](const Synchronizer& s, const Message&, const std::vector<ScanBundle>&) { EXPECT_LE(s.pending_bundles(), 3u); });
  ASSERT_EQ(bundles.size(), 20u);
  for (const ScanBundle& b : bundles) {
    const bool touches = b.t_end > base_time() + Duration::milliseconds(1000) &&
                         b.t_start < base_time() + Duration::milliseconds(1300);
    // Emitted before the IMU came back (not covered) or after (gap): never complete, never silently.
    EXPECT_EQ(b.complete(), !touches) << "bundle " << b.index;
    if (touches) {
      EXPECT_TRUE(b.imu_gap || !b.imu_covers_window);
    }
  }
}

TEST(Sync, EarlyMessagesAreDroppedUnlessTheStreamConfirmsTheJump) {
  const std::vector<LidarSpec> specs = two_lidars();
  const std::vector<Message> clean = test::make_messages(specs, Duration::microseconds(2500), Duration::milliseconds(2300));
  Synchronizer reference_sync = make_sync(options_for(specs));
  const std::vector<ScanBundle> reference = test::run_sync(reference_sync, clean);

  std::vector<Message> ms = clean;
  // A primary scan and an IMU sample stamped 1000 s in the future, in the middle of the run.
  Message bogus_scan = ms[find_lidar(ms, 0, 7)];
  bogus_scan.cloud.stamp += Duration::seconds(1000.0);
  bogus_scan.scan = 1000;
  ms.insert(ms.begin() + static_cast<std::ptrdiff_t>(find_lidar(ms, 0, 7)) + 1, bogus_scan);
  Message bogus_imu;
  bogus_imu.imu.stamp = base_time() + Duration::seconds(1000.5);
  ms.insert(ms.begin() + static_cast<std::ptrdiff_t>(find_lidar(ms, 0, 9)), bogus_imu);
  Synchronizer sync = make_sync(options_for(specs));
  const std::vector<ScanBundle> bundles = test::run_sync(sync, ms);
  ASSERT_EQ(bundles.size(), reference.size());
  for (size_t k = 0; k < bundles.size(); ++k) {
    EXPECT_EQ(point_keys(bundles[k]), point_keys(reference[k]));
    EXPECT_TRUE(bundles[k].complete());
  }
  EXPECT_EQ(sync.statistics().lidars[0].scans_early, 1u);
  EXPECT_EQ(sync.statistics().imu.early, 1u);
}

TEST(Sync, AJumpOfAllStreamsIsFollowed) {
  // The data jumps 100 s ahead after 1 s (a recording paused): the first message after the jump is held
  // as early, the second confirms it, and the bundles after the jump come out complete again.
  const std::vector<LidarSpec> specs = two_lidars();
  std::vector<Message> ms = test::make_messages(specs, Duration::microseconds(2500), Duration::milliseconds(2300));
  const Time cut = base_time() + Duration::milliseconds(1000);
  for (Message& m : ms) {
    if (m.arrival < cut) continue;
    m.arrival += Duration::seconds(100.0);
    m.imu.stamp += Duration::seconds(100.0);
    m.cloud.stamp += Duration::seconds(100.0);
  }
  // Lidar points' f(t) uses the original times; check only counts and flags here.
  Synchronizer sync = make_sync(options_for(specs));
  const std::vector<ScanBundle> bundles = test::run_sync(sync, ms);
  ASSERT_GE(bundles.size(), 18u);
  EXPECT_EQ(sync.statistics().imu.early, 1u);
  size_t complete_after_jump = 0;
  for (const ScanBundle& b : bundles) {
    if (b.t_start > base_time() + Duration::seconds(100.0) && b.complete()) ++complete_after_jump;
  }
  EXPECT_GE(complete_after_jump, 8u);
}

TEST(Sync, BadInputIsCountedNotFatal) {
  const std::vector<LidarSpec> specs = two_lidars();
  Synchronizer sync = make_sync(options_for(specs));
  PointCloud cloud = test::make_scan(specs[0], 0, 0);
  cloud.points[3].x = std::nanf("");
  cloud.points[4].z = INFINITY;
  EXPECT_TRUE(sync.add_lidar(0, cloud).ok());
  EXPECT_EQ(sync.statistics().lidars[0].points_invalid, 2u);
  const Status bad_index = sync.add_lidar(2, cloud);
  ASSERT_FALSE(bad_index.ok());
  EXPECT_NE(bad_index.error().message.find("lidar index 2"), std::string::npos);
  ImuSample nan;
  nan.stamp = base_time();
  nan.gyro.x() = std::nan("");
  sync.add_imu(nan);
  EXPECT_EQ(sync.statistics().imu.invalid, 1u);
  sync.finish();
  const auto b = sync.next_bundle();
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->lidars[0].points, 998u);
  EXPECT_FALSE(b->imu_covers_window);
  EXPECT_FALSE(b->complete());
  EXPECT_FALSE(sync.next_bundle().has_value());
}

TEST(Sync, OptionsAreValidated) {
  SyncOptions o = options_for(two_lidars());
  EXPECT_TRUE(o.validate().ok());
  SyncOptions bad = o;
  bad.primary_lidar = 2;
  EXPECT_FALSE(bad.validate().ok());
  EXPECT_FALSE(Synchronizer::create(bad).ok());
  bad = o;
  bad.window_period = Duration::seconds(3.0);
  EXPECT_FALSE(bad.validate().ok());
  bad = o;
  bad.buffer_duration = Duration::milliseconds(300);
  const Status s = bad.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("buffer_duration"), std::string::npos);
  bad = o;
  bad.lidars.clear();
  EXPECT_FALSE(bad.validate().ok());
}

TEST(Sync, AnElevationCorrectionRaisesEveryPointOfItsLidarKeepingRangeAndAzimuth) {
  const std::vector<LidarSpec> specs = two_lidars();
  const std::vector<Message> messages = test::make_messages(specs, Duration::microseconds(2500), Duration::milliseconds(1000));
  SyncOptions o = options_for(specs);
  constexpr double kDelta = 0.205 * M_PI / 180.0;  // KITTI's HDL-64E correction
  o.lidars[1].elevation_correction_deg = 0.205;
  Synchronizer sync = make_sync(o);
  const std::vector<ScanBundle> bundles = test::run_sync(sync, messages);
  ASSERT_GE(bundles.size(), 8u);
  size_t checked[2] = {0, 0};
  for (const ScanBundle& b : bundles) {
    const PointCloud& c = b.points_body;
    for (size_t i = 0; i < c.size(); ++i) {
      const Point& p = c.points[i];
      const Eigen::Vector3d got = specs[p.lidar_id].T_body_lidar.inverse() * p.xyz_d();
      const Eigen::Vector3d f = test::lidar_point_at(c.point_time(i), p.lidar_id);
      if (p.lidar_id == 0) {
        ASSERT_LT((got - f).norm(), 1e-4);  // the other lidar untouched
      } else {
        const double elevation = std::atan2(f.z(), f.head<2>().norm());
        ASSERT_NEAR(got.norm(), f.norm(), 1e-4);
        ASSERT_NEAR(std::atan2(got.y(), got.x()), std::atan2(f.y(), f.x()), 1e-5);
        ASSERT_NEAR(std::atan2(got.z(), got.head<2>().norm()), elevation + kDelta, 1e-5);
      }
      ++checked[p.lidar_id];
    }
  }
  EXPECT_GT(checked[0], 5000u);
  EXPECT_GT(checked[1], 3000u);
}

TEST(Sync, OptionsFromSensors) {
  SensorOptions sensors;
  sensors.lidars.resize(2);
  sensors.lidars[1].topic = "/other";
  sensors.lidars[1].time_offset = Duration::milliseconds(-7);
  sensors.lidars[1].sweep_period = Duration::milliseconds(50);
  sensors.lidars[1].T_body_lidar = pose(0.5, Eigen::Vector3d::UnitX(), {1, 2, 3});
  sensors.lidars[1].elevation_correction_deg = 0.205;
  sensors.primary_lidar = 1;
  sensors.imu.max_gap = Duration::milliseconds(40);
  const SyncOptions with = sync_options_from_sensors(sensors, true);
  const SyncOptions without = sync_options_from_sensors(sensors, false);
  EXPECT_TRUE(with.validate().ok());
  EXPECT_EQ(with.lidars.size(), 2u);
  EXPECT_EQ(with.lidars[1].time_offset, Duration::milliseconds(-7));
  EXPECT_EQ(without.lidars[1].time_offset, Duration());
  EXPECT_EQ(with.window_period, Duration::milliseconds(50));
  EXPECT_EQ(with.primary_lidar, 1);
  EXPECT_EQ(with.imu_max_gap, Duration::milliseconds(40));
  EXPECT_LT((with.lidars[1].T_body_lidar.p - Eigen::Vector3d(1, 2, 3)).norm(), 1e-15);
  EXPECT_EQ(with.lidars[1].elevation_correction_deg, 0.205);
  EXPECT_EQ(with.lidars[0].elevation_correction_deg, 0.0);
}

}  // namespace
}  // namespace slict::odometry
