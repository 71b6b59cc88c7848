#pragma once
// Internal: the two SensorSource implementations and what they share.
#include <memory>
#include <string>
#include <vector>

#include "sensor_reorder.hpp"
#include "slict/io/sensor_source.hpp"

namespace slict::io::detail {

/// Per-stream stamp checks before an event enters the reorder buffer: a stamp equal to the stream's
/// previous one is a duplicate (false: drop it), one below it is counted out of order.
class StreamStampCheck {
 public:
  void reset(size_t streams) { last_.assign(streams, Last{}); }
  bool accept(size_t stream, Time stamp, StreamStats& stats);

 private:
  struct Last {
    bool any = false;
    Time stamp;
  };
  std::vector<Last> last_;
};

/// Tie priority in the reorder buffer: the IMU first, then lidars by index.
inline int event_priority(const SensorEvent& e) { return e.is_imu() ? 0 : 1 + e.scan().lidar_index; }

/// Delivery time of a decoded scan: its last kept point (sensor_source.hpp).
inline Time scan_delivery_time(const LidarScan& scan) {
  return scan.cloud.stamp + (scan.cloud.empty() ? Duration() : scan.stats.time_max);
}

Result<std::unique_ptr<SensorSource>> open_bag_source(const std::string& path, const SensorOptions& options,
                                                      const SourceOptions& source_options);
Result<std::unique_ptr<SensorSource>> open_kitti_source(const std::string& path, const SensorOptions& options,
                                                        const SourceOptions& source_options);

}  // namespace slict::io::detail
