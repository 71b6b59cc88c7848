// KITTI raw Velodyne scans: .bin points, rings from the storage order, per-point times from azimuth
// (kitti_raw.hpp documents the conventions and where they come from).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

#include "slict/io/kitti_raw.hpp"
#include "slict/msgs/cloud_fields.hpp"

namespace slict::io {
namespace {

/// The sweep start relative to the stamp, and the azimuth where the sweep is cut.
struct SweepGeometry {
  Duration stamp_after_start;
  double cut_azimuth = 0.0;
};

SweepGeometry sweep_geometry(const KittiScanOptions& options) {
  switch (options.stamp_position) {
    case KittiStampPosition::kSweepStart: return {Duration(), 0.0};
    case KittiStampPosition::kSweepEnd: return {options.sweep_period, 0.0};
    case KittiStampPosition::kSweepMiddle: break;
  }
  return {options.sweep_period / 2, std::numbers::pi};
}

const char* stamp_position_name(KittiStampPosition p) {
  switch (p) {
    case KittiStampPosition::kSweepStart: return "sweep start";
    case KittiStampPosition::kSweepEnd: return "sweep end";
    case KittiStampPosition::kSweepMiddle: break;
  }
  return "mid-sweep";
}

Status check_scan_options(const KittiScanOptions& o) {
  if (o.sweep_period.ns() <= 0 || o.sweep_period.ns() > std::numeric_limits<int32_t>::max()) {
    return make_error(ErrorCode::kInvalidArgument, "KITTI sweep_period must be in (0, 2.1] s");
  }
  if (!(o.min_range >= 0) || !(o.max_range >= o.min_range)) {
    return make_error(ErrorCode::kInvalidArgument, "KITTI min_range/max_range: need 0 <= min_range <= max_range");
  }
  return ok_status();
}

double azimuth_ccw(const Point& p) {
  const double a = std::atan2(static_cast<double>(p.y), static_cast<double>(p.x));
  return a < 0 ? a + 2.0 * std::numbers::pi : a;
}

}  // namespace

std::string KittiScanOptions::to_string() const {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "%s, stamp %s, %.4g s sweep, %s",
                direction == SpinDirection::kClockwise ? "cw" : "ccw", stamp_position_name(stamp_position),
                sweep_period.seconds(), azimuth_times ? "times from azimuth" : "instantaneous");
  return buf;
}

uint32_t assign_kitti_rings(std::span<Point> points) {
  if (points.empty()) return 0;
  uint32_t run = 0;
  double previous = azimuth_ccw(points[0]);
  for (Point& p : points) {
    double a = azimuth_ccw(p);
    // Straight ahead (y quantised to 0) after half a turn ends the current run rather than starting one.
    if (p.y == 0.0f && p.x > 0.0f && previous > std::numbers::pi) a = 2.0 * std::numbers::pi;
    if (a < previous - std::numbers::pi) ++run;  // back from just right of ahead to just left of it
    previous = a;
    p.ring = static_cast<uint16_t>(std::min<uint32_t>(run, Point::kNoRing - 1));
  }
  return run + 1;
}

Result<std::vector<Point>> read_kitti_bin(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return make_error(ErrorCode::kNotFound, path + ": cannot open");
  const std::streamoff size = in.tellg();
  if (size < 0) return make_error(ErrorCode::kIo, path + ": cannot read the size");
  if (size % 16 != 0) {
    return make_error(ErrorCode::kCorrupt, path + ": size " + std::to_string(size) +
                                               " bytes is not a multiple of 16 (x y z reflectance float32)");
  }
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size)) return make_error(ErrorCode::kIo, path + ": read failed");
  const bool swap = msgs::detail::needs_swap(false);
  std::vector<Point> points(bytes.size() / 16);
  for (size_t i = 0; i < points.size(); ++i) {
    const uint8_t* b = bytes.data() + 16 * i;
    Point& p = points[i];
    p.x = msgs::detail::load<float>(b, swap);
    p.y = msgs::detail::load<float>(b + 4, swap);
    p.z = msgs::detail::load<float>(b + 8, swap);
    p.intensity = msgs::detail::load<float>(b + 12, swap);
  }
  assign_kitti_rings(points);
  return points;
}

Result<KittiScan> KittiRawDataset::read_scan(size_t index, const KittiScanOptions& options) const {
  if (index >= scan_count()) {
    return make_error(ErrorCode::kInvalidArgument, "scan " + std::to_string(index) + " of " + std::to_string(scan_count()));
  }
  SLICT_RETURN_IF_ERROR(check_scan_options(options));
  SLICT_ASSIGN_OR_RETURN(std::vector<Point> raw, read_kitti_bin(scan_path(index)));
  KittiScan scan;
  scan.file_points = raw.size();
  msgs::CloudDecodeStats& s = scan.stats;
  s.input_points = raw.size();
  s.intensity_field = "reflectance";
  s.ring_field = "run order";
  const double min2 = options.min_range * options.min_range, max2 = options.max_range * options.max_range;
  std::vector<Point>& kept = scan.cloud.points;
  kept.reserve(raw.size());
  for (const Point& p : raw) {
    switch (msgs::detail::classify_point(double{p.x}, double{p.y}, double{p.z}, min2, max2)) {
      case msgs::detail::Verdict::kNan: ++s.dropped_nan; continue;
      case msgs::detail::Verdict::kZero: ++s.dropped_zero; continue;
      case msgs::detail::Verdict::kRange: ++s.dropped_range; continue;
      case msgs::detail::Verdict::kKeep: kept.push_back(p);
    }
  }
  s.kept = kept.size();
  scan.cloud.frame_id = "velo";
  const Time stamp = scan_times_[index] + options.time_offset;
  if (options.azimuth_times) {
    const SweepGeometry g = sweep_geometry(options);
    msgs::assign_azimuth_times(kept, msgs::AzimuthTiming{options.direction, options.sweep_period, false, g.cut_azimuth});
    scan.cloud.stamp = stamp - g.stamp_after_start;
    s.time_source = msgs::PointTimeSource::kAzimuth;
  } else {
    scan.cloud.stamp = stamp;
    s.time_source = msgs::PointTimeSource::kInstantaneous;
  }
  s.time_convention = options.to_string();
  msgs::detail::finish_point_stats(kept, s);
  return scan;
}

}  // namespace slict::io
