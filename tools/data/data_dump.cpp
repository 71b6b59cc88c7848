// slict_data dump: one JSON line per message of a topic (bags) or per scan / OXTS record (KITTI raw).
#include <cstring>
#include <limits>
#include <ostream>

#include "data_commands.hpp"
#include "json_writer.hpp"
#include "slict/io/kitti_raw.hpp"
#include "slict/io/message_reader.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace slict::data {
namespace {

void json_stamp(JsonWriter& j, std::string_view key, Time t) {
  j.field(key, t.to_string());
  j.field(std::string(key) + "_ns", t.ns());
}

void json_header(JsonWriter& j, const msgs::HeaderMsg& h) {
  j.key("header").begin_object().field("seq", static_cast<uint64_t>(h.seq));
  json_stamp(j, "stamp", h.stamp);
  j.field("frame_id", h.frame_id).end_object();
}

void json_point(JsonWriter& j, const Point& p) {
  j.begin_object().field("x", p.x).field("y", p.y).field("z", p.z).field("intensity", p.intensity);
  if (p.ring == Point::kNoRing) {
    j.key("ring").null();
  } else {
    j.field("ring", static_cast<uint64_t>(p.ring));
  }
  j.field("dt_ns", static_cast<int64_t>(p.dt_ns)).end_object();
}

void json_stats(JsonWriter& j, const msgs::CloudDecodeStats& s) {
  j.key("decode").begin_object().field("input_points", s.input_points).field("kept", s.kept);
  j.field("dropped_nan", s.dropped_nan).field("dropped_zero", s.dropped_zero).field("dropped_range", s.dropped_range);
  j.field("bad_ring", s.bad_ring).field("time_field", s.time_field).field("time_convention", s.time_convention);
  j.field("intensity_field", s.intensity_field).field("ring_field", s.ring_field).field("rings", s.rings);
  j.field("time_min_ns", s.time_min.ns()).field("time_max_ns", s.time_max.ns()).end_object();
}

/// The options dump decodes with: every point kept, driver time conventions, instantaneous when no time.
LidarOptions dump_lidar_options() {
  LidarOptions o;
  o.min_range = 0.0;
  o.max_range = std::numeric_limits<double>::max();
  o.missing_time = MissingPointTime::kInstantaneous;
  return o;
}

template <class T>
double as_double(const uint8_t* bytes) {
  T v;
  std::memcpy(&v, bytes, sizeof(T));
  return static_cast<double>(v);
}

/// The first element of field `f` of the point at `base`, or NaN when it does not fit the data.
double raw_value(const msgs::PointCloud2Msg& m, size_t base, const msgs::PointFieldMsg& f) {
  const uint32_t size = msgs::datatype_size(f.datatype);
  if (size == 0 || base + f.offset + size > m.data.size()) return std::numeric_limits<double>::quiet_NaN();
  uint8_t b[8] = {};
  for (uint32_t k = 0; k < size; ++k) b[k] = m.data[base + f.offset + (m.is_bigendian ? size - 1 - k : k)];
  switch (f.datatype) {  // the host is little-endian (x86-64, aarch64)
    case msgs::PointFieldMsg::kInt8: return as_double<int8_t>(b);
    case msgs::PointFieldMsg::kUint8: return as_double<uint8_t>(b);
    case msgs::PointFieldMsg::kInt16: return as_double<int16_t>(b);
    case msgs::PointFieldMsg::kUint16: return as_double<uint16_t>(b);
    case msgs::PointFieldMsg::kInt32: return as_double<int32_t>(b);
    case msgs::PointFieldMsg::kUint32: return as_double<uint32_t>(b);
    case msgs::PointFieldMsg::kFloat32: return as_double<float>(b);
    default: return as_double<double>(b);
  }
}

/// The first `n` points as every field's first element, by name (null when a field does not fit).
void json_raw_points(JsonWriter& j, const msgs::PointCloud2Msg& m, uint64_t n) {
  j.key("points").begin_array();
  uint64_t done = 0;
  for (uint32_t r = 0; r < m.height && done < n; ++r) {
    for (uint32_t c = 0; c < m.width && done < n; ++c, ++done) {
      const size_t base = size_t{r} * m.row_step + size_t{c} * m.point_step;
      j.begin_object();
      for (const msgs::PointFieldMsg& f : m.fields) j.field(f.name, raw_value(m, base, f));
      j.end_object();
    }
  }
  j.end_array();
}

void json_cloud(JsonWriter& j, const msgs::PointCloud2Msg& m, const DumpArgs& args) {
  json_header(j, m.header);
  j.field("height", m.height).field("width", m.width).key("fields").begin_array();
  for (const msgs::PointFieldMsg& f : m.fields) {
    j.begin_object().field("name", f.name).field("offset", f.offset).field("datatype", msgs::datatype_name(f.datatype));
    j.field("count", f.count).end_object();
  }
  j.end_array().field("is_bigendian", m.is_bigendian).field("point_step", m.point_step).field("row_step", m.row_step);
  j.field("is_dense", m.is_dense).field("data_bytes", static_cast<uint64_t>(m.data.size()));
  if (args.raw) {
    json_raw_points(j, m, args.points);
    return;
  }
  const Result<msgs::DecodedCloud> d = msgs::decode_cloud(m, dump_lidar_options());
  if (!d.ok()) {
    j.field("decode_error", d.error().to_string());
    return;
  }
  json_stats(j, d->stats);
  json_stamp(j, "sweep_start", d->cloud.stamp);
  j.key("points").begin_array();
  for (size_t i = 0; i < d->cloud.size() && i < args.points; ++i) json_point(j, d->cloud.points[i]);
  j.end_array();
}

void json_imu(JsonWriter& j, const msgs::ImuMsg& m) {
  json_header(j, m.header);
  j.numbers("orientation", m.orientation, 4).numbers("orientation_covariance", m.orientation_covariance, 9);
  j.numbers("angular_velocity", m.angular_velocity, 3);
  j.numbers("angular_velocity_covariance", m.angular_velocity_covariance, 9);
  j.numbers("linear_acceleration", m.linear_acceleration, 3);
  j.numbers("linear_acceleration_covariance", m.linear_acceleration_covariance, 9);
}

Status dump_message(const io::Message& msg, const DumpArgs& args, std::ostream& out) {
  JsonWriter j;
  j.begin_object().field("topic", msg.topic->name);
  json_stamp(j, "log_time", msg.log_time);
  if (msgs::is_pointcloud2_type(msg.topic->type)) {
    SLICT_ASSIGN_OR_RETURN(const msgs::PointCloud2Msg m, io::decode_pointcloud2(msg.data, msg.topic->encoding));
    json_cloud(j, m, args);
  } else if (msgs::is_imu_type(msg.topic->type)) {
    SLICT_ASSIGN_OR_RETURN(const msgs::ImuMsg m, io::decode_imu(msg.data, msg.topic->encoding));
    json_imu(j, m);
  } else {
    j.field("type", msg.topic->type).field("bytes", static_cast<uint64_t>(msg.data.size()));
  }
  out << j.end_object().str() << "\n";
  return ok_status();
}

Status dump_bag(const DumpArgs& args, std::ostream& out) {
  SLICT_ASSIGN_OR_RETURN(const std::unique_ptr<io::MessageReader> reader, io::open_bag(args.dataset));
  const io::TopicInfo* topic = nullptr;
  std::string list;
  for (const io::TopicInfo& t : reader->topics()) {
    if (t.name == args.topic) topic = &t;
    list += " " + t.name;
  }
  if (topic == nullptr) return make_error(ErrorCode::kNotFound, "topic " + args.topic + " is not in the bag; topics:" + list);
  uint64_t count = 0;
  bool stopped = false;
  const Status st = reader->read({args.topic}, [&](const io::Message& m) -> Status {
    if (args.limit != 0 && count >= args.limit) {
      stopped = true;
      return make_error(ErrorCode::kFailed, "limit reached");
    }
    ++count;
    const Status s = dump_message(m, args, out);
    return s.ok() ? s : s.error().wrap(m.topic->name + " message recorded at " + m.log_time.to_string());
  });
  return stopped ? ok_status() : st;
}

Status dump_kitti_scan(const io::KittiRawDataset& ds, size_t i, const DumpArgs& args, std::ostream& out) {
  JsonWriter j;
  j.begin_object().field("topic", "velodyne_points").field("index", static_cast<uint64_t>(i));
  json_stamp(j, "stamp", ds.scan_times()[i]);
  j.field("file", ds.scan_path(i));
  if (args.raw) {
    SLICT_ASSIGN_OR_RETURN(const std::vector<Point> pts, io::read_kitti_bin(ds.scan_path(i)));
    j.field("points_in_file", static_cast<uint64_t>(pts.size())).key("points").begin_array();
    for (size_t k = 0; k < pts.size() && k < args.points; ++k) {
      j.begin_object().field("x", pts[k].x).field("y", pts[k].y).field("z", pts[k].z);
      j.field("reflectance", pts[k].intensity).end_object();
    }
    j.end_array();
  } else {
    SLICT_ASSIGN_OR_RETURN(const io::KittiScan scan, ds.read_scan(i));
    j.field("points_in_file", scan.file_points);
    json_stats(j, scan.stats);
    json_stamp(j, "sweep_start", scan.cloud.stamp);
    j.key("points").begin_array();
    for (size_t k = 0; k < scan.cloud.size() && k < args.points; ++k) json_point(j, scan.cloud.points[k]);
    j.end_array();
  }
  out << j.end_object().str() << "\n";
  return ok_status();
}

Status dump_kitti_oxts(const io::KittiRawDataset& ds, size_t i, std::ostream& out) {
  SLICT_ASSIGN_OR_RETURN(const io::OxtsRecord r, ds.read_oxts(i));
  JsonWriter j;
  j.begin_object().field("topic", "oxts").field("index", static_cast<uint64_t>(i));
  json_stamp(j, "stamp", r.stamp);
  for (size_t k = 0; k < io::OxtsRecord::kCount; ++k) j.field(io::oxts_field_names()[k], r.values[k]);
  const ImuSample s = r.imu_sample();
  j.key("imu").begin_object().numbers("accel", s.accel.data(), 3).numbers("gyro", s.gyro.data(), 3).end_object();
  out << j.end_object().str() << "\n";
  return ok_status();
}

Status dump_kitti(const DumpArgs& args, std::ostream& out) {
  SLICT_ASSIGN_OR_RETURN(const io::KittiRawDataset ds, io::KittiRawDataset::open(args.dataset));
  const bool scans = args.topic == "velodyne_points";
  if (!scans && args.topic != "oxts") {
    return make_error(ErrorCode::kNotFound, "KITTI raw topics are velodyne_points and oxts, not " + args.topic);
  }
  const size_t n = scans ? ds.scan_count() : ds.oxts_count();
  for (size_t i = 0; i < n && (args.limit == 0 || i < args.limit); ++i) {
    SLICT_RETURN_IF_ERROR(scans ? dump_kitti_scan(ds, i, args, out) : dump_kitti_oxts(ds, i, out));
  }
  return ok_status();
}

}  // namespace

Status run_dump(const DumpArgs& args, std::ostream& out) {
  return io::is_kitti_raw_path(args.dataset) ? dump_kitti(args, out) : dump_bag(args, out);
}

}  // namespace slict::data
