#pragma once
// The dataset layer under slict_offline: a recorded dataset (any bag open_bag() reads, or a KITTI raw
// folder) as one time-ordered stream of sensor events, decoded under the SensorOptions conventions.
//
// Event order: every event has a delivery time, `SensorEvent::stamp`: an IMU sample's stamp, and for a
// scan the time of its last kept point (cloud.stamp + time_max: the instant a live driver could publish
// it), so every IMU sample up to a scan's end comes before the scan. Bags are read in record order; a
// bounded reorder buffer (SourceOptions::reorder_window) sorts by delivery time (ties: IMU first, then
// lidars by index, then file order). Counted per stream, never fatal: messages whose stamp goes back
// against the previous one of the same stream (out_of_order: reordered when within the window),
// repeated stamps on one stream (duplicates: dropped), and events that arrive later than the window
// allows (dropped_late). Undecodable messages are errors naming topic and record time, unless
// SourceOptions::skip_bad_messages (then counted in bad_messages).
//
// Time: StampSource kHeader uses the header stamp, kReceive the bag's record time (the same LidarOptions
// conventions then apply to it). Scans are in the lidar frame and IMU samples in the IMU frame; the
// extrinsics stay with the caller (SensorOptions, or a dataset's calibration in SourceInfo).
//
// KITTI raw: lidar 0 is the Velodyne, the IMU the OXTS records (frame i of both). The scan conventions
// come from SourceOptions::kitti (defaults: KITTI's own, see kitti_raw.hpp); LidarOptions contributes
// time_offset, min_range and max_range, ImuOptions time_offset; topic names are not used. Lidar options
// that say otherwise than SourceOptions::kitti are reported in SourceInfo::warnings.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/sensors.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/io/kitti_raw.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace slict::io {

struct SourceOptions {
  /// Events are held until the newest delivery time seen is this far past them.
  Duration reorder_window = Duration::milliseconds(500);
  /// Count undecodable messages and go on, instead of failing.
  bool skip_bad_messages = false;
  /// Conventions for KITTI raw folders.
  KittiScanOptions kitti;
};

/// A decoded scan of lidar `lidar_index` (the SensorOptions::lidars index).
struct LidarScan {
  int lidar_index = 0;
  PointCloud cloud;              // lidar frame; stamp = sweep start (body clock)
  msgs::CloudDecodeStats stats;
};

struct SensorEvent {
  Time stamp;                    // delivery time (see the file comment)
  std::variant<LidarScan, ImuSample> data;

  bool is_scan() const { return data.index() == 0; }
  bool is_imu() const { return data.index() == 1; }
  const LidarScan& scan() const { return std::get<0>(data); }
  LidarScan& scan() { return std::get<0>(data); }
  const ImuSample& imu() const { return std::get<1>(data); }
};

enum class StreamKind { kLidar = 0, kImu = 1 };

/// One input stream of a source.
struct StreamInfo {
  StreamKind kind = StreamKind::kLidar;
  int lidar_index = -1;          // for lidars
  std::string topic;             // bag topic, or "velodyne_points" / "oxts" for KITTI
  std::string type;              // message type
  uint64_t message_count = 0;
};

struct SourceInfo {
  std::string path;
  std::string format;            // the bag's format_name(), or "kitti raw"
  Time start_time;
  Time end_time;
  std::vector<StreamInfo> streams;
  std::vector<std::string> other_topics;  // bag topics no option names
  /// Calibration the dataset carries (KITTI: T_imu_velo from calib_imu_to_velo.txt), per lidar index.
  std::vector<std::optional<Pose>> T_imu_lidar;
  std::vector<std::string> conventions;   // one line per stream: how it is decoded
  std::vector<std::string> warnings;
};

/// Per-stream counts of the last read().
struct StreamStats {
  uint64_t messages = 0;         // read from the file
  uint64_t delivered = 0;
  uint64_t out_of_order = 0;     // stamp below the previous message of this stream
  uint64_t duplicates = 0;       // stamp equal to the previous one of this stream (dropped)
  uint64_t dropped_late = 0;     // later than the reorder window allows (dropped)
  uint64_t bad_messages = 0;     // undecodable, skipped (skip_bad_messages)
  msgs::CloudDecodeStats points;  // lidar streams: summed counts
};

struct SourceStats {
  std::vector<StreamStats> streams;  // same order as SourceInfo::streams
  uint64_t delivered = 0;
  Time first_delivered;
  Time last_delivered;
  /// "lidar 0 /os_cloud: 100 scans, 0 out of order, ..." one line per stream.
  std::string to_string(const SourceInfo& info) const;
};

/// Called once per event in time order; return true to go on, false to stop early, or an error to abort.
using SensorEventCallback = std::function<Result<bool>(SensorEvent&)>;

class SensorSource {
 public:
  virtual ~SensorSource() = default;
  virtual const SourceInfo& info() const = 0;
  /// Reads the dataset from the start, delivering events in time order. May be called again.
  virtual Status read(const SensorEventCallback& fn) = 0;
  /// Counts of the last read().
  virtual const SourceStats& stats() const = 0;
  /// A human-readable summary of info().
  std::string describe() const;
};

/// Opens `path` (a bag file or folder, or a KITTI raw root/date/drive folder) for the sensors in `options`.
/// Errors: a named topic missing (the message lists the topics there), a topic of the wrong type, an
/// invalid SensorOptions. An empty IMU topic means: no IMU.
Result<std::unique_ptr<SensorSource>> open_sensor_source(const std::string& path, const SensorOptions& options,
                                                         const SourceOptions& source_options = {});

}  // namespace slict::io
