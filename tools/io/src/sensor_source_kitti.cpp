// SensorSource over a KITTI raw drive: lidar 0 = the Velodyne scans, the IMU = the OXTS records.
#include "sensor_source_detail.hpp"

namespace slict::io::detail {
namespace {

constexpr size_t kLidarStream = 0;
constexpr size_t kImuStream = 1;

class KittiSensorSource final : public SensorSource {
 public:
  KittiSensorSource(KittiRawDataset dataset, const SensorOptions& options, const SourceOptions& source_options);
  const SourceInfo& info() const override { return info_; }
  const SourceStats& stats() const override { return stats_; }
  Status read(const SensorEventCallback& fn) override;

 private:
  void add_warnings(const LidarOptions& lidar);
  Result<SensorEvent> scan_event(size_t index) const;
  Result<SensorEvent> imu_event(size_t index) const;
  Result<bool> push(Result<SensorEvent> event, size_t stream, EventReorderBuffer& buffer, const SensorEventCallback& fn);

  KittiRawDataset dataset_;
  KittiScanOptions scan_options_;
  Duration imu_time_offset_;
  SourceOptions source_options_;
  SourceInfo info_;
  SourceStats stats_;
  StreamStampCheck stamp_check_;
};

KittiSensorSource::KittiSensorSource(KittiRawDataset dataset, const SensorOptions& options,
                                     const SourceOptions& source_options)
    : dataset_(std::move(dataset)), source_options_(source_options) {
  const LidarOptions& lidar = options.lidars[0];
  scan_options_ = source_options.kitti;
  scan_options_.time_offset = lidar.time_offset;
  // KITTI raw scans carry no per-point time: missing_time says what they get.
  if (lidar.missing_time == MissingPointTime::kInstantaneous) scan_options_.azimuth_times = false;
  if (lidar.missing_time == MissingPointTime::kAzimuth) scan_options_.azimuth_times = true;
  scan_options_.min_range = lidar.min_range;
  scan_options_.max_range = lidar.max_range;
  imu_time_offset_ = options.imu.time_offset;
  info_.path = dataset_.drive_dir();
  info_.format = "kitti raw";
  const std::vector<Time>& a = dataset_.scan_times();
  const std::vector<Time>& b = dataset_.oxts_times();
  if (!a.empty()) {
    info_.start_time = std::min(a.front(), b.front());
    info_.end_time = std::max(a.back(), b.back());
  }
  info_.streams.push_back(StreamInfo{StreamKind::kLidar, 0, "velodyne_points", "kitti velodyne .bin", a.size()});
  info_.streams.push_back(StreamInfo{StreamKind::kImu, -1, "oxts", "kitti oxts .txt", b.size()});
  info_.T_imu_lidar.assign(options.lidars.size(), std::nullopt);
  info_.T_imu_lidar[0] = dataset_.calibration().T_velo_imu.inverse();
  info_.conventions.push_back("lidar 0 velodyne_points: " + scan_options_.to_string() + ", range [" +
                              std::to_string(scan_options_.min_range) + ", " + std::to_string(scan_options_.max_range) +
                              "] m, rings from the storage order");
  info_.conventions.push_back("imu oxts: accel (ax, ay, az), gyro (wx, wy, wz), IMU frame x forward y left z up");
  add_warnings(lidar);
}

void KittiSensorSource::add_warnings(const LidarOptions& lidar) {
  const KittiScanOptions& k = scan_options_;
  if (lidar.spin_direction != k.direction) {
    info_.warnings.push_back("lidar 0 spin_direction is not used for KITTI raw; the scans are read as " + k.to_string());
  }
  const bool start_ok = lidar.stamp_position == StampPosition::kStart && k.stamp_position == KittiStampPosition::kSweepStart;
  const bool end_ok = lidar.stamp_position == StampPosition::kEnd && k.stamp_position == KittiStampPosition::kSweepEnd;
  if (!start_ok && !end_ok) {
    info_.warnings.push_back("lidar 0 stamp_position is not used for KITTI raw; the scans are read as " + k.to_string());
  }
  if (lidar.sweep_period != k.sweep_period) {
    info_.warnings.push_back("lidar 0 sweep_period is not used for KITTI raw; the scans are read as " + k.to_string());
  }
  if (lidar.missing_time == MissingPointTime::kError) {
    info_.warnings.push_back("lidar 0 missing_time is error, but KITTI raw scans carry no per-point time: read as " +
                             k.to_string() + " (set missing_time to azimuth or instantaneous)");
  }
}

Result<SensorEvent> KittiSensorSource::scan_event(size_t index) const {
  SLICT_ASSIGN_OR_RETURN(KittiScan scan, dataset_.read_scan(index, scan_options_));
  LidarScan ls{0, std::move(scan.cloud), std::move(scan.stats)};
  SensorEvent event;
  event.stamp = scan_delivery_time(ls);
  event.data = std::move(ls);
  return event;
}

Result<SensorEvent> KittiSensorSource::imu_event(size_t index) const {
  SLICT_ASSIGN_OR_RETURN(const OxtsRecord record, dataset_.read_oxts(index));
  SensorEvent event;
  event.data = record.imu_sample(imu_time_offset_);
  event.stamp = event.imu().stamp;
  return event;
}

Result<bool> KittiSensorSource::push(Result<SensorEvent> event, size_t stream, EventReorderBuffer& buffer,
                                     const SensorEventCallback& fn) {
  StreamStats& st = stats_.streams[stream];
  ++st.messages;
  if (!event.ok()) {
    if (!source_options_.skip_bad_messages) return event.error();
    ++st.bad_messages;
    return true;
  }
  const Time stamp = event->is_imu() ? event->imu().stamp : event->scan().cloud.stamp;
  if (!stamp_check_.accept(stream, stamp, st)) return true;
  if (event->is_scan()) st.points.add_counts(event->scan().stats);
  const int priority = event_priority(*event);
  return buffer.push(std::move(*event), stream, priority, fn);
}

Status KittiSensorSource::read(const SensorEventCallback& fn) {
  stats_ = SourceStats();
  stats_.streams.assign(info_.streams.size(), StreamStats());
  stamp_check_.reset(info_.streams.size());
  EventReorderBuffer buffer(source_options_.reorder_window, stats_);
  for (size_t i = 0; i < dataset_.scan_count(); ++i) {
    SLICT_ASSIGN_OR_RETURN(const bool imu_go_on, push(imu_event(i), kImuStream, buffer, fn));
    if (!imu_go_on) return ok_status();
    SLICT_ASSIGN_OR_RETURN(const bool scan_go_on, push(scan_event(i), kLidarStream, buffer, fn));
    if (!scan_go_on) return ok_status();
  }
  SLICT_ASSIGN_OR_RETURN(const bool done, buffer.flush(fn));
  (void)done;
  return ok_status();
}

}  // namespace

Result<std::unique_ptr<SensorSource>> open_kitti_source(const std::string& path, const SensorOptions& options,
                                                        const SourceOptions& source_options) {
  SLICT_ASSIGN_OR_RETURN(KittiRawDataset dataset, KittiRawDataset::open(path));
  return std::unique_ptr<SensorSource>(std::make_unique<KittiSensorSource>(std::move(dataset), options, source_options));
}

}  // namespace slict::io::detail
