#pragma once
// Synchronisation of one or several lidars and one IMU (METHOD.md step 1, paper Sec. III-A).
//
// Every lidar is a continuous, time-ordered stream of points in the body frame: a scan's points are moved
// by the lidar's extrinsic (p_body = T_body_lidar p_lidar) and stamped t = cloud.stamp + time_offset +
// dt_ns. The primary lidar's scans drive the window: primary scan k, stamped at its sweep start s_k,
// ends at t_k = s_k + window_period, and the bundle P_k holds every lidar's points in
// [t_k - window_period, t_k) (the start clipped to the previous bundle's end, so no point is used twice),
// with the IMU samples that cover the interval (the last one at or before the start through the first one
// at or after the end, for interpolation).
//
// Robustness, all counted in SyncStatistics, never a crash:
// - duplicated scans (same lidar, same stamp) and IMU samples (same stamp) are dropped;
// - out-of-order messages are put in their place while their interval has not been emitted;
// - late data (times before the end of the last emitted bundle) is dropped;
// - early messages (more than max_lead ahead of every stream) are dropped, unless the next message of the
//   same stream confirms the jump (then the stream really moved on);
// - a bundle waits until every secondary lidar's received scans cover [t_start, t_end) (holes up to
//   scan_gap_tolerance ignored; a scan stamped s covers [s, s + sweep_period) and its points) and the IMU
//   reaches t_end, but only until the primary is more than max_latency ahead of t_end (data time, so
//   offline runs are deterministic); then it is emitted without the missing part, which is counted; a
//   stream that timed out without reaching the bundle's end (it stopped, rather than lost a message) is
//   not waited for again until it publishes;
// - an IMU gap longer than imu_max_gap inside (or at the ends of) a bundle flags the bundle;
// - a stream's data older than buffer_duration behind that stream's newest stamp is dropped (bounded
//   memory, even when the primary lidar is silent).
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "slict/interfaces/options.hpp"
#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/sensors.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/interfaces/types.hpp"

namespace slict::odometry {

/// How one lidar's scans enter the body-frame stream.
struct LidarStreamOptions final : Options {
  Pose T_body_lidar;                                  // p_body = T_body_lidar p_lidar
  Duration time_offset;                               // t_body = cloud.stamp + time_offset + dt_ns
  Duration sweep_period = Duration::milliseconds(100);  // a scan stamped s says the stream reached s + this
  double elevation_correction_deg = 0;                // added to each point's elevation before T_body_lidar

  void describe(FieldVisitor& v) override;
};

struct SyncOptions final : Options {
  std::vector<LidarStreamOptions> lidars = std::vector<LidarStreamOptions>(1);
  int primary_lidar = 0;
  Duration window_period = Duration::milliseconds(100);  // Delta: the primary lidar's sweep period
  Duration max_latency = Duration::milliseconds(200);    // bounded wait for the other streams
  Duration scan_gap_tolerance = Duration::milliseconds(10);  // smaller holes in a lidar's coverage are ignored
  Duration imu_max_gap = Duration::milliseconds(100);    // a longer step between IMU samples is a gap
  Duration max_lead = Duration::seconds(1.0);            // farther ahead of every stream: early
  Duration buffer_duration = Duration::seconds(3.0);     // data this far behind its stream's newest: dropped

  void describe(FieldVisitor& v) override;
  Status validate() const override;
};

/// Sync options from the sensor configuration: extrinsics, sweep periods, the primary lidar, the IMU's
/// max_gap. Clouds from msgs::decode_cloud() are already in the body clock (it adds LidarOptions::
/// time_offset), so pass apply_time_offsets = false for them; true for clouds still in the lidar clock.
SyncOptions sync_options_from_sensors(const SensorOptions& sensors, bool apply_time_offsets);

struct LidarSyncStatistics {
  uint64_t scans_received = 0;
  uint64_t scans_accepted = 0;      // kept (some of their points may still be late)
  uint64_t scans_duplicate = 0;     // same stamp as a scan already received: dropped
  uint64_t scans_out_of_order = 0;  // older than the newest scan of this lidar, still accepted
  uint64_t scans_late = 0;          // had points in already-emitted time (those points dropped)
  uint64_t scans_early = 0;         // too far ahead of every stream: dropped
  uint64_t scans_invalid = 0;       // stamp so far from zero that window arithmetic would overflow: dropped
  /// Every received point ends in exactly one of: emitted, rejected, late, between_windows, expired,
  /// invalid, or still buffered (Synchronizer::buffered_points()).
  uint64_t points_received = 0;
  uint64_t points_rejected = 0;     // in duplicate, early or invalid scans
  uint64_t points_emitted = 0;
  uint64_t points_late = 0;         // time before the end of the last emitted bundle
  uint64_t points_between_windows = 0;  // in a gap between two bundles (primary stamps jumped)
  uint64_t points_expired = 0;      // buffered longer than buffer_duration without being emitted
  uint64_t points_invalid = 0;      // non-finite coordinates
  uint64_t bundles_missed = 0;      // bundles emitted without waiting for this lidar to cover them
};

struct ImuSyncStatistics {
  uint64_t received = 0;
  uint64_t accepted = 0;
  uint64_t duplicate = 0;
  uint64_t out_of_order = 0;
  uint64_t late = 0;
  uint64_t early = 0;
  uint64_t invalid = 0;             // non-finite values
  uint64_t expired = 0;
  uint64_t gaps = 0;                // steps longer than imu_max_gap between consecutive samples
  Duration longest_gap;
};

struct SyncStatistics {
  std::vector<LidarSyncStatistics> lidars;
  ImuSyncStatistics imu;
  uint64_t bundles_emitted = 0;
  uint64_t bundles_imu_gap = 0;        // flagged: a step longer than imu_max_gap (uncovered ends included)
  uint64_t bundles_imu_uncovered = 0;  // the IMU samples do not reach t_start or t_end
  uint64_t bundles_incomplete = 0;  // some lidar missed (timed out)

  /// One line per stream, for logs and reports.
  std::string to_string() const;
};

/// One lidar's part of a bundle.
struct LidarContribution {
  size_t points = 0;
  bool complete = true;  // false: emitted on timeout before this lidar's scans covered the interval
};

/// The scan P_k: every lidar's points in [t_start, t_end) and the IMU samples around it.
struct ScanBundle {
  uint64_t index = 0;  // 0, 1, 2, ... in emission order
  Time t_start;
  Time t_end;
  /// Body frame; stamp = t_start, dt_ns = t - t_start in [0, t_end - t_start); sorted by time;
  /// lidar_id = index of the lidar in SyncOptions::lidars.
  PointCloud points_body;
  /// Time-ordered, unique stamps: the last sample at or before t_start (or the first after it, when none
  /// is) through the first at or after t_end (or the last one received). When the primary lidar paused (t_start
  /// after the previous bundle's end), from the last sample at or before that end: the motion across the pause.
  std::vector<ImuSample> imu;
  std::vector<LidarContribution> lidars;
  bool imu_covers_window = false;  // imu has a sample at or before t_start and one at or after t_end
  bool imu_gap = false;            // imu_longest_gap > imu_max_gap
  Duration imu_longest_gap;        // longest step between samples, an uncovered end counting as a step

  bool complete() const;           // every lidar complete, the IMU covers the window without a gap
};

/// Not thread-safe: one thread adds data and takes bundles.
class Synchronizer {
 public:
  /// Fails when the options do not validate.
  static Result<Synchronizer> create(SyncOptions options);

  /// A scan of lidar `lidar_index` in its own frame, stamped at its sweep start. Only a lidar index outside
  /// the options' lidar list is an error; everything wrong with the data is counted.
  Status add_lidar(size_t lidar_index, const PointCloud& cloud_lidar);
  /// An IMU sample in the body frame and clock.
  void add_imu(const ImuSample& sample);
  /// The oldest bundle whose data is complete, or whose wait has timed out; nullopt when none is ready.
  std::optional<ScanBundle> next_bundle();
  /// End of input: pending bundles are emitted with whatever data there is, without waiting.
  void finish();

  const SyncStatistics& statistics() const { return stats_; }
  const SyncOptions& options() const { return options_; }
  size_t pending_bundles() const { return pending_ends_ns_.size(); }
  size_t buffered_points() const;
  size_t buffered_imu_samples() const { return imu_.size(); }

 private:
  struct TimedPoint {
    int64_t t_ns;
    Point p_body;
  };
  /// One accepted scan's remaining points, sorted by time; points before `next` are consumed.
  struct Chunk {
    std::vector<TimedPoint> points;
    size_t next = 0;
  };
  struct LidarStream {
    std::map<int64_t, Chunk> chunks;     // by body-clock stamp
    std::deque<int64_t> recent_stamps;   // for duplicate detection, bounded
    std::optional<int64_t> newest_stamp_ns;
    std::map<int64_t, int64_t> coverage;  // disjoint [start, end) of received scans, merged
    std::optional<int64_t> newest_end_ns;  // the latest end of any received scan
    std::optional<int64_t> rejected_early_ns;
    bool silent = false;
  };

  explicit Synchronizer(SyncOptions options);

  bool is_early(std::optional<int64_t>& rejected_early_ns, int64_t t_ns) const;
  void note_stamp(int64_t t_ns);
  bool is_duplicate(const LidarStream& stream, int64_t stamp_ns) const;
  Chunk make_chunk(size_t lidar_index, const PointCloud& cloud, int64_t stamp_ns);
  void insert_imu(const ImuSample& sample);
  void expire_lidar(LidarStream& stream, LidarSyncStatistics& stats);
  void expire_imu();
  void add_coverage(LidarStream& stream, int64_t start_ns, int64_t end_ns) const;
  bool covers(const LidarStream& stream, int64_t start_ns, int64_t end_ns) const;
  int64_t window_start(int64_t t_end_ns) const;
  bool ready(int64_t t_end_ns) const;
  ScanBundle emit(int64_t t_end_ns);
  void collect_points(int64_t t_start_ns, int64_t t_end_ns, ScanBundle& bundle);
  void collect_imu(int64_t t_start_ns, int64_t t_end_ns, ScanBundle& bundle);

  SyncOptions options_;
  SyncStatistics stats_;
  std::vector<LidarStream> lidars_;
  std::deque<ImuSample> imu_;
  std::optional<int64_t> imu_newest_ns_;
  std::optional<int64_t> imu_rejected_early_ns_;
  bool imu_silent_ = false;
  std::set<int64_t> pending_ends_ns_;
  std::optional<int64_t> primary_newest_end_ns_;
  std::optional<int64_t> emitted_end_ns_;
  std::optional<int64_t> newest_ns_;  // newest accepted stamp of any stream (early detection)
  uint64_t next_index_ = 0;
  bool finished_ = false;
};

}  // namespace slict::odometry
