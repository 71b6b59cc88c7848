#pragma once
// KITTI raw "sync" folders (shared/data/README.md §1):
//   <date>/calib_imu_to_velo.txt                       R (3x3 row-major), T (m): X_velo = R X_imu + T
//   <date>/<drive>_sync/velodyne_points/timestamps.txt one "YYYY-MM-DD HH:MM:SS.nnnnnnnnn" per scan
//   <date>/<drive>_sync/velodyne_points/data/NNNNNNNNNN.bin   float32 LE x y z reflectance per point
//   <date>/<drive>_sync/oxts/timestamps.txt
//   <date>/<drive>_sync/oxts/data/NNNNNNNNNN.txt      30 numbers (oxts/dataformat.txt)
// Time stamps are read as UTC (KITTI names no zone) into exact nanoseconds.
//
// Scan conventions (KittiScanOptions), from KITTI's raw-data readme and its timestamp files:
// - The Velodyne rotates counter-clockwise (readme: "The velodyne rotates in counter-clockwise
//   direction"), and the cameras, whose time the synced timestamps.txt gives, are triggered when it faces
//   forward (+x). In KITTI's own velodyne_points/timestamps_start.txt / timestamps.txt /
//   timestamps_end.txt the forward instant lies in the middle of each sweep (51.8 ms after the start and
//   before the end of a 103.6 ms sweep), so the sweep is cut behind the car (azimuth +-180 deg).
//   Default: KittiStampPosition::kSweepMiddle. Per-point times follow from azimuth (raw scans carry
//   none and are not motion-compensated); cloud.stamp is the sweep start, dt_ns in [0, sweep_period].
// - Rings: each file holds 64 runs, one per laser, each with azimuth growing counter-clockwise from
//   just left of straight ahead round to just right of it. Point::ring = the run index (0 = the first
//   run, the highest laser, +2.4 deg; 63 the lowest, -23.6 deg on drive 0005): a new run starts where the
//   azimuth falls back by more than half a turn (a point exactly ahead, y = 0 after the 1 cm quantisation,
//   ends a run that is past half a turn).
// OXTS records become ImuSamples: accel = (ax, ay, az), gyro = (wx, wy, wz), in the IMU/vehicle frame
// (x forward, y left, z up), specific force (az ~ +9.8 m/s^2 when level). The f/l/u values are in an
// earth-parallel frame and are not the IMU's axes.
#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/sensors.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace slict::io {

/// Which instant of the sweep a KITTI scan's timestamp names: the lidar faces forward then; the sweep
/// is cut behind the car (middle), or at the front (start: the sweep begins facing forward; end: it ends
/// facing forward).
enum class KittiStampPosition { kSweepStart = 0, kSweepMiddle = 1, kSweepEnd = 2 };

struct KittiScanOptions {
  KittiStampPosition stamp_position = KittiStampPosition::kSweepMiddle;
  SpinDirection direction = SpinDirection::kCounterClockwise;
  Duration sweep_period = Duration::milliseconds(100);
  /// false: every point at the timestamp (dt 0, cloud.stamp = the timestamp + time_offset).
  bool azimuth_times = true;
  Duration time_offset;          // added to every scan stamp
  double min_range = 0.0;        // m; closer returns are dropped and counted
  double max_range = 1e9;        // m
  /// "ccw, stamp mid-sweep, 0.1 s sweep"
  std::string to_string() const;
};

/// calib_imu_to_velo.txt. R is KITTI's published 7-digit matrix (orthonormal to ~1e-7); T_velo_imu uses
/// the nearest rotation (polar decomposition / SVD).
struct KittiCalibration {
  std::string calib_time;        // "25-May-2012 16:47:16" ("" when absent)
  std::array<double, 9> R{};     // row-major, as in the file
  std::array<double, 3> T{};     // m
  Pose T_velo_imu;               // p_velo = T_velo_imu * p_imu
};

/// One OXTS line: the 30 values in dataformat.txt order.
struct OxtsRecord {
  enum Index : size_t {
    kLat = 0, kLon, kAlt, kRoll, kPitch, kYaw, kVn, kVe, kVf, kVl, kVu, kAx, kAy, kAz, kAf, kAl, kAu,
    kWx, kWy, kWz, kWf, kWl, kWu, kPosAccuracy, kVelAccuracy, kNavstat, kNumsats, kPosmode, kVelmode,
    kOrimode, kCount
  };
  Time stamp;
  std::array<double, kCount> values{};

  double operator[](Index i) const { return values[i]; }
  /// accel (ax, ay, az), gyro (wx, wy, wz), stamp + time_offset.
  ImuSample imu_sample(Duration time_offset = Duration()) const;
};
/// The dataformat.txt names, in order ("lat", "lon", ..., "orimode").
const std::array<const char*, OxtsRecord::kCount>& oxts_field_names();

struct KittiScan {
  PointCloud cloud;              // velodyne frame, frame_id "velo"
  msgs::CloudDecodeStats stats;
  uint64_t file_points = 0;      // file size / 16
};

/// An opened KITTI raw drive. open() reads the timestamps and the calibration and lists the data files;
/// scans and OXTS records are read on demand.
class KittiRawDataset {
 public:
  /// `path`: the drive folder (<drive>_sync), the date folder holding exactly one drive, or a root holding
  /// exactly one date folder with one drive. Errors name missing files, count mismatches (data files vs
  /// timestamps lines, scans vs OXTS records), gaps in the file numbering and malformed lines (file:line).
  static Result<KittiRawDataset> open(const std::string& path);

  const std::string& drive_dir() const { return drive_dir_; }
  const std::string& date_dir() const { return date_dir_; }
  /// "2011_09_26_drive_0005_sync"
  std::string drive_name() const;
  size_t scan_count() const { return scan_times_.size(); }
  size_t oxts_count() const { return oxts_times_.size(); }
  const std::vector<Time>& scan_times() const { return scan_times_; }
  const std::vector<Time>& oxts_times() const { return oxts_times_; }
  const KittiCalibration& calibration() const { return calibration_; }
  std::string scan_path(size_t index) const;
  std::string oxts_path(size_t index) const;
  /// File size / 16 without reading the points.
  Result<uint64_t> scan_point_count(size_t index) const;

  Result<KittiScan> read_scan(size_t index, const KittiScanOptions& options = {}) const;
  Result<OxtsRecord> read_oxts(size_t index) const;

 private:
  std::string drive_dir_;
  std::string date_dir_;
  std::vector<Time> scan_times_;
  std::vector<Time> oxts_times_;
  KittiCalibration calibration_;
};

/// True when `path` looks like a KITTI raw root, date or drive folder (without checking every file).
bool is_kitti_raw_path(const std::string& path);

/// Parses "YYYY-MM-DD HH:MM:SS[.fraction]" (up to 9 fraction digits) as UTC.
Result<Time> parse_kitti_timestamp(const std::string& text);
/// Reads `path` (a KITTI .bin) into points x y z intensity with ring = run index (see the file comment),
/// dt 0. Errors for a size that is not a multiple of 16.
Result<std::vector<Point>> read_kitti_bin(const std::string& path);
/// Sets ring = run index on points in KITTI's storage order; returns the number of runs.
uint32_t assign_kitti_rings(std::span<Point> points);

}  // namespace slict::io
