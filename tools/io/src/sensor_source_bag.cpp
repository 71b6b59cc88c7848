// SensorSource over any bag open_bag() reads: PointCloud2 and Imu topics named by SensorOptions.
#include <map>

#include "sensor_source_detail.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::io::detail {
namespace {

std::string with_slash(const std::string& topic) { return !topic.empty() && topic[0] != '/' ? "/" + topic : topic; }

/// names[value], or "?" for a value outside the enum.
template <class E, size_t N>
const char* enum_name(E value, const char* const (&names)[N]) {
  const auto i = static_cast<size_t>(value);
  return i < N ? names[i] : "?";
}

std::string lidar_convention(const LidarOptions& o, size_t index) {
  static const char* const units[] = {"auto", "ns", "us", "ms", "s"};
  static const char* const refs[] = {"auto", "relative", "absolute", "sweep_start"};
  static const char* const missing[] = {"error", "azimuth", "instantaneous"};
  return "lidar " + std::to_string(index) + " " + o.topic + ": time_field " + o.time_field + ", unit " +
         enum_name(o.time_unit, units) + ", reference " + enum_name(o.time_reference, refs) + ", missing " +
         enum_name(o.missing_time, missing) + ", stamp at sweep " +
         (o.stamp_position == StampPosition::kEnd ? "end" : "start") + ", range [" + std::to_string(o.min_range) +
         ", " + std::to_string(o.max_range) + "] m";
}

class BagSensorSource final : public SensorSource {
 public:
  BagSensorSource(std::unique_ptr<MessageReader> reader, SensorOptions options, SourceOptions source_options)
      : reader_(std::move(reader)), options_(std::move(options)), source_options_(source_options) {}

  Status init(const std::string& path);
  const SourceInfo& info() const override { return info_; }
  const SourceStats& stats() const override { return stats_; }
  Status read(const SensorEventCallback& fn) override;

 private:
  struct Route {
    size_t stream = 0;
    int lidar_index = -1;  // -1: the IMU
  };
  Status add_stream(const std::string& topic, StreamKind kind, int lidar_index);
  Result<SensorEvent> decode(const Message& m, const Route& route) const;
  Result<bool> handle(const Message& m, EventReorderBuffer& buffer, const SensorEventCallback& fn);

  std::unique_ptr<MessageReader> reader_;
  SensorOptions options_;
  SourceOptions source_options_;
  SourceInfo info_;
  SourceStats stats_;
  std::map<std::string, Route> routes_;  // bag topic name -> stream
  StreamStampCheck stamp_check_;
};

Status BagSensorSource::add_stream(const std::string& topic, StreamKind kind, int lidar_index) {
  const TopicInfo* found = nullptr;
  for (const TopicInfo& t : reader_->topics()) {
    if (with_slash(t.name) == with_slash(topic)) found = &t;
  }
  const char* what = kind == StreamKind::kLidar ? "lidar" : "imu";
  if (found == nullptr) {
    std::string list;
    for (const TopicInfo& t : reader_->topics()) list += " " + t.name + " [" + t.type + "]";
    return make_error(ErrorCode::kNotFound, std::string(what) + " topic " + topic + " is not in the bag; topics:" +
                                                (list.empty() ? " none" : list));
  }
  const bool type_ok = kind == StreamKind::kLidar ? msgs::is_pointcloud2_type(found->type) : msgs::is_imu_type(found->type);
  if (!type_ok) {
    return make_error(ErrorCode::kUnsupported, std::string(what) + " topic " + found->name + " has type " + found->type +
                                                   ", not " + (kind == StreamKind::kLidar ? "PointCloud2" : "Imu"));
  }
  if (routes_.count(found->name) != 0) {
    return make_error(ErrorCode::kInvalidArgument, "topic " + found->name + " is named for two sensors");
  }
  routes_[found->name] = Route{info_.streams.size(), kind == StreamKind::kLidar ? lidar_index : -1};
  info_.streams.push_back(StreamInfo{kind, lidar_index, found->name, found->type, found->message_count});
  return ok_status();
}

Status BagSensorSource::init(const std::string& path) {
  info_.path = path;
  info_.format = reader_->format_name();
  info_.start_time = reader_->start_time();
  info_.end_time = reader_->end_time();
  info_.warnings = reader_->warnings();
  for (size_t i = 0; i < options_.lidars.size(); ++i) {
    SLICT_RETURN_IF_ERROR(add_stream(options_.lidars[i].topic, StreamKind::kLidar, static_cast<int>(i)));
    info_.conventions.push_back(lidar_convention(options_.lidars[i], i));
  }
  if (!options_.imu.topic.empty()) {
    SLICT_RETURN_IF_ERROR(add_stream(options_.imu.topic, StreamKind::kImu, -1));
    info_.conventions.push_back("imu " + options_.imu.topic + (options_.imu.accel_in_g ? ": accel in g" : ": accel in m/s^2"));
  }
  info_.conventions.push_back(std::string("stamps from ") +
                              (options_.stamp_source == StampSource::kReceive ? "the bag record time" : "the header"));
  info_.T_imu_lidar.assign(options_.lidars.size(), std::nullopt);
  for (const TopicInfo& t : reader_->topics()) {
    if (routes_.count(t.name) == 0) info_.other_topics.push_back(t.name);
  }
  return ok_status();
}

Result<SensorEvent> BagSensorSource::decode(const Message& m, const Route& route) const {
  const bool receive = options_.stamp_source == StampSource::kReceive;
  SensorEvent event;
  if (route.lidar_index < 0) {
    SLICT_ASSIGN_OR_RETURN(msgs::ImuMsg msg, decode_imu(m.data, m.topic->encoding));
    if (receive) msg.header.stamp = m.log_time;
    SLICT_ASSIGN_OR_RETURN(ImuSample sample, msgs::decode_imu_sample(msg, options_.imu));
    event.stamp = sample.stamp;
    event.data = std::move(sample);
    return event;
  }
  SLICT_ASSIGN_OR_RETURN(msgs::PointCloud2Msg msg, decode_pointcloud2(m.data, m.topic->encoding));
  if (receive) msg.header.stamp = m.log_time;
  const auto index = static_cast<size_t>(route.lidar_index);
  SLICT_ASSIGN_OR_RETURN(msgs::DecodedCloud decoded, msgs::decode_cloud(msg, options_.lidars[index], static_cast<uint8_t>(index)));
  LidarScan scan{route.lidar_index, std::move(decoded.cloud), std::move(decoded.stats)};
  event.stamp = scan_delivery_time(scan);
  event.data = std::move(scan);
  return event;
}

Result<bool> BagSensorSource::handle(const Message& m, EventReorderBuffer& buffer, const SensorEventCallback& fn) {
  const auto it = routes_.find(m.topic->name);
  if (it == routes_.end()) return true;
  const Route& route = it->second;
  StreamStats& st = stats_.streams[route.stream];
  ++st.messages;
  Result<SensorEvent> event = decode(m, route);
  if (!event.ok()) {
    if (!source_options_.skip_bad_messages) {
      return event.error().wrap(m.topic->name + " message recorded at " + m.log_time.to_string());
    }
    ++st.bad_messages;
    return true;
  }
  const Time stamp = event->is_imu() ? event->imu().stamp : event->scan().cloud.stamp;
  if (!stamp_check_.accept(route.stream, stamp, st)) return true;
  if (event->is_scan()) st.points.add_counts(event->scan().stats);
  const int priority = event_priority(*event);
  return buffer.push(std::move(*event), route.stream, priority, fn);
}

Status BagSensorSource::read(const SensorEventCallback& fn) {
  stats_ = SourceStats();
  stats_.streams.assign(info_.streams.size(), StreamStats());
  stamp_check_.reset(info_.streams.size());
  EventReorderBuffer buffer(source_options_.reorder_window, stats_);
  std::vector<std::string> topics;
  for (const StreamInfo& s : info_.streams) topics.push_back(s.topic);
  bool stopped = false;
  const Status status = reader_->read(topics, [&](const Message& m) -> Status {
    SLICT_ASSIGN_OR_RETURN(const bool go_on, handle(m, buffer, fn));
    if (go_on) return ok_status();
    stopped = true;
    return make_error(ErrorCode::kFailed, "stopped by the caller");
  });
  if (stopped) return ok_status();
  SLICT_RETURN_IF_ERROR(status);
  SLICT_ASSIGN_OR_RETURN(const bool done, buffer.flush(fn));
  (void)done;
  return ok_status();
}

}  // namespace

Result<std::unique_ptr<SensorSource>> open_bag_source(const std::string& path, const SensorOptions& options,
                                                      const SourceOptions& source_options) {
  SLICT_ASSIGN_OR_RETURN(std::unique_ptr<MessageReader> reader, open_bag(path));
  auto source = std::make_unique<BagSensorSource>(std::move(reader), options, source_options);
  SLICT_RETURN_IF_ERROR(source->init(path));
  return std::unique_ptr<SensorSource>(std::move(source));
}

}  // namespace slict::io::detail
