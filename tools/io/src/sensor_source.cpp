// open_sensor_source(): KITTI raw folder or bag, plus the text summaries of sources and their counts.
#include "slict/io/sensor_source.hpp"

#include <cstdio>

#include "sensor_source_detail.hpp"

namespace slict::io {
namespace detail {

bool StreamStampCheck::accept(size_t stream, Time stamp, StreamStats& stats) {
  Last& last = last_[stream];
  if (last.any && stamp == last.stamp) {
    ++stats.duplicates;
    return false;
  }
  if (last.any && stamp < last.stamp) ++stats.out_of_order;
  last.any = true;
  last.stamp = stamp;
  return true;
}

}  // namespace detail

namespace {

std::string stream_label(const StreamInfo& s) {
  return s.kind == StreamKind::kLidar ? "lidar " + std::to_string(s.lidar_index) + " " + s.topic : "imu " + s.topic;
}

}  // namespace

std::string SensorSource::describe() const {
  const SourceInfo& in = info();
  char span[96];
  std::snprintf(span, sizeof(span), "%.3f s", (in.end_time - in.start_time).seconds());
  std::string out = in.path + ": " + in.format + ", " + in.start_time.to_string() + " .. " + in.end_time.to_string() +
                    " (" + span + ")\n";
  for (const StreamInfo& s : in.streams) {
    out += "  " + stream_label(s) + " [" + s.type + "]: " + std::to_string(s.message_count) + " messages\n";
  }
  for (const std::string& c : in.conventions) out += "  convention: " + c + "\n";
  for (size_t i = 0; i < in.T_imu_lidar.size(); ++i) {
    if (!in.T_imu_lidar[i]) continue;
    const Pose& T = *in.T_imu_lidar[i];
    char buf[192];
    std::snprintf(buf, sizeof(buf), "  calibration T_imu_lidar%zu: t [%.6f %.6f %.6f] q [%.8f %.8f %.8f %.8f]\n", i,
                  T.p.x(), T.p.y(), T.p.z(), T.q.x(), T.q.y(), T.q.z(), T.q.w());
    out += buf;
  }
  if (!in.other_topics.empty()) {
    out += "  other topics:";
    for (const std::string& t : in.other_topics) out += " " + t;
    out += "\n";
  }
  for (const std::string& w : in.warnings) out += "  warning: " + w + "\n";
  return out;
}

std::string SourceStats::to_string(const SourceInfo& info) const {
  std::string out;
  for (size_t i = 0; i < streams.size() && i < info.streams.size(); ++i) {
    const StreamStats& s = streams[i];
    out += stream_label(info.streams[i]) + ": " + std::to_string(s.messages) + " read, " + std::to_string(s.delivered) +
           " delivered, " + std::to_string(s.out_of_order) + " out of order, " + std::to_string(s.duplicates) +
           " duplicates, " + std::to_string(s.dropped_late) + " late, " + std::to_string(s.bad_messages) + " bad";
    if (info.streams[i].kind == StreamKind::kLidar) {
      const msgs::CloudDecodeStats& p = s.points;
      out += "; points " + std::to_string(p.input_points) + " in, " + std::to_string(p.kept) + " kept, " +
             std::to_string(p.dropped_nan) + " nan, " + std::to_string(p.dropped_zero) + " zero, " +
             std::to_string(p.dropped_range) + " out of range";
    }
    out += "\n";
  }
  return out;
}

Result<std::unique_ptr<SensorSource>> open_sensor_source(const std::string& path, const SensorOptions& options,
                                                         const SourceOptions& source_options) {
  const Status valid = options.validate();
  if (!valid.ok()) return valid.error().wrap("sensor options");
  if (source_options.reorder_window < Duration()) {
    return make_error(ErrorCode::kInvalidArgument, "reorder_window must not be negative");
  }
  if (is_kitti_raw_path(path)) return detail::open_kitti_source(path, options, source_options);
  return detail::open_bag_source(path, options, source_options);
}

}  // namespace slict::io
