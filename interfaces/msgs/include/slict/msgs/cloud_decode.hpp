#pragma once
// sensor_msgs/PointCloud2 and sensor_msgs/Imu -> slict's sensor types, with every convention explicit
// (LidarOptions / ImuOptions in interfaces/sensors.hpp), and the inverse for writers and the simulator.
//
// Decoding a cloud (decode_cloud):
// - Points stay in the lidar frame (T_body_lidar is the caller's business). Coordinates from the fields
//   "x", "y", "z" (float32 or float64, either byte order, any offsets inside point_step).
// - Intensity from the first present of "intensity", "reflectivity", "signal" (any numeric type, value
//   copied unscaled); 0 when none is present. Ring from the first present of "ring", "channel", "line"
//   (any numeric type; the value must be an integer in [0, 65534], 65535 means "no ring"; other values
//   keep the point with Point::kNoRing and are counted in bad_ring).
// - Dropped and counted, in this order, on the coordinates as float32 (what the point keeps): a
//   non-finite coordinate (dropped_nan; float64 values beyond float range too), x = y = z = 0 (the "no
//   return" of organised clouds, dropped_zero), range |p| outside [min_range, max_range] (dropped_range).
// - A header stamp beyond +-4e18 ns (year 2096) is an error.
// - Stamp: cloud.stamp is the sweep start in the body clock:
//     stamp = header.stamp + time_offset                  (stamp_position start)
//     stamp = header.stamp + time_offset - sweep_period   (stamp_position end)
//   and Point::dt_ns = (time of the point in the body clock) - stamp.
// - Per-point time, field chosen by time_field: "auto" takes the first present of "t", "offset_time",
//   "time", "timestamp"; a name takes that field (missing: treated as no field); "none" ignores them.
//   Unit (time_unit auto): by the driver convention of the name: t (Ouster) and offset_time (Livox)
//   nanoseconds, time (Velodyne) and timestamp (Hesai, Robosense) seconds; another name needs an explicit
//   time_unit. Any numeric type; integers are converted exactly. Reference (time_reference auto): a cloud
//   whose largest |value| exceeds 1e6 s is absolute (Unix time in the lidar clock, + time_offset), else
//   the values are offsets from the header stamp (so negative for an end-stamped Velodyne cloud);
//   time_reference sweep_start: offsets from the sweep start (header.stamp - sweep_period when
//   end-stamped, as NTU VIRAL's Ouster clouds).
//   Absolute times in float32 (resolution >= 64 s) are rejected. A dt_ns that does not fit int32
//   (+-2.1 s) is an error naming the point, the value and the convention (usually a wrong unit).
// - No time field (or "none"), by missing_time: kError -> an error naming the fields found;
//   kInstantaneous -> every point at the header instant (dt = 0, or sweep_period when end-stamped);
//   kAzimuth -> assign_azimuth_times() below with the first kept point as the sweep start.
// - Bad layouts are errors naming the fields found: no x/y/z, x/y/z not float32/float64, a used field
//   with an unknown datatype or reaching past point_step, point_step 0, row_step < width * point_step,
//   data.size() != row_step * height.
#include <cstdint>
#include <span>
#include <string>

#include "slict/interfaces/sensors.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::msgs {

/// Where the per-point times of a decoded cloud came from.
enum class PointTimeSource { kField = 0, kAzimuth = 1, kInstantaneous = 2 };

/// What decode_cloud() did with one cloud. Counts add up: input_points = kept + dropped_nan +
/// dropped_zero + dropped_range.
struct CloudDecodeStats {
  uint64_t input_points = 0;   // width * height
  uint64_t kept = 0;
  uint64_t dropped_nan = 0;    // a coordinate NaN or infinite
  uint64_t dropped_zero = 0;   // x = y = z = 0
  uint64_t dropped_range = 0;  // outside [min_range, max_range]
  uint64_t bad_ring = 0;       // kept, with Point::kNoRing: ring value not an integer in [0, 65534]
  PointTimeSource time_source = PointTimeSource::kInstantaneous;
  std::string time_field;       // the field the times came from ("" unless kField)
  std::string time_convention;  // e.g. "uint32 ns relative", "float64 s absolute", "azimuth ccw 0.1 s"
  std::string intensity_field;  // "" when the cloud has none
  std::string ring_field;       // "" when the cloud has none
  uint32_t rings = 0;           // distinct ring values among kept points
  Duration time_min;            // earliest kept point, relative to the cloud stamp (0 when none kept)
  Duration time_max;            // latest kept point, relative to the cloud stamp (0 when none kept)

  Duration time_span() const { return time_max - time_min; }
  /// Adds the counts of `o` (input..bad_ring); the strings and times are left as they are.
  void add_counts(const CloudDecodeStats& o);
  /// "123397 in, 123397 kept, 0 nan, 0 zero, 0 range; time t (uint32 ns relative) span 0.099 s"
  std::string to_string() const;
};

struct DecodedCloud {
  PointCloud cloud;
  CloudDecodeStats stats;
};

/// PointCloud2 -> PointCloud under `options` (see the file comment). `lidar_id` goes into every point.
Result<DecodedCloud> decode_cloud(const PointCloud2Msg& msg, const LidarOptions& options, uint8_t lidar_id = 0);
/// The same with the point bytes apart from the message (whose own `data` is not read): a cloud decoded
/// where it lies, in a transport's buffer, without a copy.
Result<DecodedCloud> decode_cloud(const PointCloud2Msg& msg, std::span<const uint8_t> bytes, const LidarOptions& options,
                                  uint8_t lidar_id = 0);

/// Imu -> ImuSample: stamp = header.stamp + time_offset, gyro = angular_velocity (rad/s), accel =
/// linear_acceleration (times options.gravity when accel_in_g). A NaN or infinite value is an error
/// naming the field. Orientation and covariances are not used.
Result<ImuSample> decode_imu_sample(const ImuMsg& msg, const ImuOptions& options);

/// "x:float32@0 y:float32@4 z:float32@8 intensity:uint8@12 (point_step 16, big-endian)", for messages.
std::string describe_fields(const PointCloud2Msg& msg);
/// "float32", "uint16", ... ; "datatype 9" for an unknown code.
std::string datatype_name(uint8_t datatype);
/// Size in bytes of a PointField datatype; 0 for an unknown code.
uint32_t datatype_size(uint8_t datatype);

/// Per-point times from azimuth, for spinning lidars without a time field. The angle swept since the
/// sweep start, in the spin direction (seen from above, z up; ccw = azimuth atan2(y, x) grows),
/// divided by 2 pi and times sweep_period gives dt_ns, clamped to [0, sweep_period].
struct AzimuthTiming {
  SpinDirection direction = SpinDirection::kCounterClockwise;
  Duration sweep_period = Duration::milliseconds(100);
  /// true: the points are in firing order and the first one starts the sweep; each ring (or, without
  /// rings, each run of points between backward jumps of more than half a turn) handles the seam like
  /// LOAM: before half a turn, an angle beyond 3/2 turn belongs to the start (dt 0); after it, an angle
  /// below 1/2 turn belongs to the end (dt = sweep_period).
  /// false: a pure function of azimuth with the sweep cut at `start_azimuth` (rad, atan2 convention).
  bool first_point_starts_sweep = true;
  double start_azimuth = 0.0;
};
/// Sets dt_ns of every point; points at the origin (no azimuth) get dt 0.
void assign_azimuth_times(std::span<Point> points, const AzimuthTiming& timing);

/// Which per-point time field make_pointcloud2() writes, as the drivers do.
enum class CloudTimeConvention {
  kOusterT = 0,          // "t" uint32, ns from the header stamp
  kVelodyneTime = 1,     // "time" float32, s from the header stamp
  kLivoxOffsetTime = 2,  // "offset_time" uint32, ns from the header stamp
  kHesaiTimestamp = 3,   // "timestamp" float64, absolute s (Unix time of each point)
  kNone = 4,             // no time field
};

/// The PointCloud2 layout make_pointcloud2() writes. Fields are packed in this order, each aligned to
/// its size: x y z, intensity (unless intensity_datatype is 0), ring (uint16, when `ring`), the time
/// field; point_step is rounded up to 4 bytes plus `padding` bytes.
struct CloudLayout {
  CloudTimeConvention time = CloudTimeConvention::kOusterT;
  bool xyz_float64 = false;
  uint8_t intensity_datatype = PointFieldMsg::kFloat32;  // any PointField type; integers round and clamp
  bool ring = true;
  bool big_endian = false;
  uint32_t padding = 0;
  /// > 1: an organised cloud of `height` rows; width = ceil(points / height), the last row padded with
  /// NaN points (which decode_cloud drops and counts as dropped_nan).
  uint32_t height = 1;
  /// kEnd: header.stamp = cloud.stamp + sweep_period and relative times are offsets from that (unless
  /// relative_to_sweep_start).
  StampPosition stamp_position = StampPosition::kStart;
  /// Relative times count from the sweep start (cloud.stamp) even when end-stamped, as NTU VIRAL's Ouster
  /// driver writes them (decode with time_reference sweep_start).
  bool relative_to_sweep_start = false;
  Duration sweep_period = Duration::milliseconds(100);
};

/// PointCloud (stamp = sweep start, dt_ns per point) -> PointCloud2 in `layout`; header.frame_id =
/// cloud.frame_id. Fails when a time does not fit the field (a negative offset in an unsigned field,
/// beyond 4.29 s) or the layout is invalid (unknown intensity datatype, height 0).
Result<PointCloud2Msg> make_pointcloud2(const PointCloud& cloud, const CloudLayout& layout);

/// The inverse of decode_imu_sample() with accel_in_g off and time_offset 0: header stamp, gyro, accel;
/// orientation identity with covariance[0] = -1 ("no orientation", REP 145), other covariances 0.
ImuMsg make_imu_msg(const ImuSample& sample, const std::string& frame_id);

}  // namespace slict::msgs
