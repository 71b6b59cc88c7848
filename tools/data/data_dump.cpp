// slict_data dump: one JSON line per message of a topic (bags) or per scan / OXTS record (KITTI raw).
#include <cstring>
#include <limits>
#include <ostream>

#include "data_commands.hpp"
#include "slict/cli/json.hpp"
#include "slict/io/kitti_raw.hpp"
#include "slict/io/message_reader.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace slict::data {
namespace {

using cli::Json;
using cli::json_float;

void json_stamp(Json& j, const std::string& key, Time t) {
  j[key] = t.to_string();
  j[key + "_ns"] = t.ns();
}

Json json_header(const msgs::HeaderMsg& h) {
  Json j = {{"seq", h.seq}};
  json_stamp(j, "stamp", h.stamp);
  j["frame_id"] = h.frame_id;
  return j;
}

Json json_point(const Point& p) {
  Json j = {{"x", json_float(p.x)}, {"y", json_float(p.y)}, {"z", json_float(p.z)},
            {"intensity", json_float(p.intensity)}};
  j["ring"] = p.ring == Point::kNoRing ? Json() : Json(p.ring);
  j["dt_ns"] = p.dt_ns;
  return j;
}

Json json_stats(const msgs::CloudDecodeStats& s) {
  return {{"input_points", s.input_points}, {"kept", s.kept}, {"dropped_nan", s.dropped_nan},
          {"dropped_zero", s.dropped_zero}, {"dropped_range", s.dropped_range}, {"bad_ring", s.bad_ring},
          {"time_field", s.time_field}, {"time_convention", s.time_convention},
          {"intensity_field", s.intensity_field}, {"ring_field", s.ring_field}, {"rings", s.rings},
          {"time_min_ns", s.time_min.ns()}, {"time_max_ns", s.time_max.ns()}};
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
Json json_raw_points(const msgs::PointCloud2Msg& m, uint64_t n) {
  Json points = Json::array();
  uint64_t done = 0;
  for (uint32_t r = 0; r < m.height && done < n; ++r) {
    for (uint32_t c = 0; c < m.width && done < n; ++c, ++done) {
      const size_t base = size_t{r} * m.row_step + size_t{c} * m.point_step;
      Json p = Json::object();
      for (const msgs::PointFieldMsg& f : m.fields) p[f.name] = raw_value(m, base, f);
      points.push_back(std::move(p));
    }
  }
  return points;
}

void json_cloud(Json& j, const msgs::PointCloud2Msg& m, const DumpArgs& args) {
  j["header"] = json_header(m.header);
  j["height"] = m.height;
  j["width"] = m.width;
  Json& fields = j["fields"] = Json::array();
  for (const msgs::PointFieldMsg& f : m.fields) {
    fields.push_back(
        {{"name", f.name}, {"offset", f.offset}, {"datatype", msgs::datatype_name(f.datatype)}, {"count", f.count}});
  }
  j["is_bigendian"] = m.is_bigendian;
  j["point_step"] = m.point_step;
  j["row_step"] = m.row_step;
  j["is_dense"] = m.is_dense;
  j["data_bytes"] = m.data.size();
  if (args.raw) {
    j["points"] = json_raw_points(m, args.points);
    return;
  }
  const Result<msgs::DecodedCloud> d = msgs::decode_cloud(m, dump_lidar_options());
  if (!d.ok()) {
    j["decode_error"] = d.error().to_string();
    return;
  }
  j["decode"] = json_stats(d->stats);
  json_stamp(j, "sweep_start", d->cloud.stamp);
  Json& points = j["points"] = Json::array();
  for (size_t i = 0; i < d->cloud.size() && i < args.points; ++i) points.push_back(json_point(d->cloud.points[i]));
}

void json_imu(Json& j, const msgs::ImuMsg& m) {
  j["header"] = json_header(m.header);
  j["orientation"] = m.orientation;
  j["orientation_covariance"] = m.orientation_covariance;
  j["angular_velocity"] = m.angular_velocity;
  j["angular_velocity_covariance"] = m.angular_velocity_covariance;
  j["linear_acceleration"] = m.linear_acceleration;
  j["linear_acceleration_covariance"] = m.linear_acceleration_covariance;
}

Status dump_message(const io::Message& msg, const DumpArgs& args, std::ostream& out) {
  Json j = {{"topic", msg.topic->name}};
  json_stamp(j, "log_time", msg.log_time);
  if (msgs::is_pointcloud2_type(msg.topic->type)) {
    SLICT_ASSIGN_OR_RETURN(const msgs::PointCloud2Msg m, io::decode_pointcloud2(msg.data, msg.topic->encoding));
    json_cloud(j, m, args);
  } else if (msgs::is_imu_type(msg.topic->type)) {
    SLICT_ASSIGN_OR_RETURN(const msgs::ImuMsg m, io::decode_imu(msg.data, msg.topic->encoding));
    json_imu(j, m);
  } else {
    j["type"] = msg.topic->type;
    j["bytes"] = msg.data.size();
  }
  out << cli::json_text(j) << "\n";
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
  Json j = {{"topic", "velodyne_points"}, {"index", i}};
  json_stamp(j, "stamp", ds.scan_times()[i]);
  j["file"] = ds.scan_path(i);
  if (args.raw) {
    SLICT_ASSIGN_OR_RETURN(const std::vector<Point> pts, io::read_kitti_bin(ds.scan_path(i)));
    j["points_in_file"] = pts.size();
    Json& points = j["points"] = Json::array();
    for (size_t k = 0; k < pts.size() && k < args.points; ++k) {
      points.push_back({{"x", json_float(pts[k].x)}, {"y", json_float(pts[k].y)}, {"z", json_float(pts[k].z)},
                        {"reflectance", json_float(pts[k].intensity)}});
    }
  } else {
    SLICT_ASSIGN_OR_RETURN(const io::KittiScan scan, ds.read_scan(i));
    j["points_in_file"] = scan.file_points;
    j["decode"] = json_stats(scan.stats);
    json_stamp(j, "sweep_start", scan.cloud.stamp);
    Json& points = j["points"] = Json::array();
    for (size_t k = 0; k < scan.cloud.size() && k < args.points; ++k) points.push_back(json_point(scan.cloud.points[k]));
  }
  out << cli::json_text(j) << "\n";
  return ok_status();
}

Status dump_kitti_oxts(const io::KittiRawDataset& ds, size_t i, std::ostream& out) {
  SLICT_ASSIGN_OR_RETURN(const io::OxtsRecord r, ds.read_oxts(i));
  Json j = {{"topic", "oxts"}, {"index", i}};
  json_stamp(j, "stamp", r.stamp);
  for (size_t k = 0; k < io::OxtsRecord::kCount; ++k) j[io::oxts_field_names()[k]] = r.values[k];
  const ImuSample s = r.imu_sample();
  j["imu"] = {{"accel", {s.accel.x(), s.accel.y(), s.accel.z()}}, {"gyro", {s.gyro.x(), s.gyro.y(), s.gyro.z()}}};
  out << cli::json_text(j) << "\n";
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
