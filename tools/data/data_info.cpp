// slict_data info: what a bag or a KITTI raw folder holds, as text or one JSON object.
#include <algorithm>
#include <cstdio>
#include <ostream>

#include "data_commands.hpp"
#include "slict/cli/json.hpp"
#include "slict/io/kitti_raw.hpp"
#include "slict/io/message_reader.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::data {
namespace {

using cli::Json;

const char* topic_kind(const std::string& type) {
  if (msgs::is_pointcloud2_type(type)) return "pointcloud2";
  if (msgs::is_imu_type(type)) return "imu";
  return "other";
}

std::string seconds_text(Duration d) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f s", d.seconds());
  return buf;
}

void json_time_span(Json& j, Time start, Time end) {
  j["start"] = start.to_string();
  j["start_ns"] = start.ns();
  j["end"] = end.to_string();
  j["end_ns"] = end.ns();
  j["duration_s"] = (end - start).seconds();
}

Status bag_info(const InfoArgs& args, std::ostream& out) {
  SLICT_ASSIGN_OR_RETURN(const std::unique_ptr<io::MessageReader> reader, io::open_bag(args.dataset));
  uint64_t total = 0;
  for (const io::TopicInfo& t : reader->topics()) total += t.message_count;
  if (args.json) {
    Json j = {{"path", args.dataset}, {"format", reader->format_name()}};
    json_time_span(j, reader->start_time(), reader->end_time());
    j["message_count"] = total;
    Json& topics = j["topics"] = Json::array();
    for (const io::TopicInfo& t : reader->topics()) {
      topics.push_back({{"name", t.name}, {"type", t.type}, {"kind", topic_kind(t.type)},
                        {"encoding", t.encoding == io::Encoding::kRos1 ? "ros1" : "cdr"},
                        {"message_count", t.message_count}});
    }
    j["warnings"] = reader->warnings();
    out << cli::json_text(j) << "\n";
    return ok_status();
  }
  out << "path:      " << args.dataset << "\nformat:    " << reader->format_name() << "\n";
  out << "start:     " << reader->start_time().to_string() << "\nend:       " << reader->end_time().to_string() << "\n";
  out << "duration:  " << seconds_text(reader->end_time() - reader->start_time()) << "\nmessages:  " << total << "\n";
  out << "topics:\n";
  size_t width = 0;
  for (const io::TopicInfo& t : reader->topics()) width = std::max(width, t.name.size());
  for (const io::TopicInfo& t : reader->topics()) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), " %8llu msgs  ", static_cast<unsigned long long>(t.message_count));
    out << "  " << t.name << std::string(width - t.name.size(), ' ') << buf << t.type << "\n";
  }
  for (const std::string& w : reader->warnings()) out << "warning:   " << w << "\n";
  return ok_status();
}

struct KittiSummary {
  uint64_t total = 0, smallest = 0, largest = 0;
  std::vector<std::string> warnings;
};

Result<KittiSummary> summarise(const io::KittiRawDataset& ds) {
  KittiSummary s;
  for (size_t i = 0; i < ds.scan_count(); ++i) {
    SLICT_ASSIGN_OR_RETURN(const uint64_t n, ds.scan_point_count(i));
    s.total += n;
    s.smallest = i == 0 ? n : std::min(s.smallest, n);
    s.largest = std::max(s.largest, n);
  }
  if (ds.scan_count() > 0 && ds.scan_times() == ds.oxts_times()) {
    s.warnings.push_back("velodyne_points/timestamps.txt equals oxts/timestamps.txt: the scan stamps are the OXTS record "
                         "times, not the Velodyne's own");
  }
  return s;
}

Time first_time(const io::KittiRawDataset& ds) {
  return ds.scan_count() == 0 ? Time() : std::min(ds.scan_times().front(), ds.oxts_times().front());
}
Time last_time(const io::KittiRawDataset& ds) {
  return ds.scan_count() == 0 ? Time() : std::max(ds.scan_times().back(), ds.oxts_times().back());
}

void kitti_json(const InfoArgs& args, const io::KittiRawDataset& ds, const KittiSummary& s, std::ostream& out) {
  const io::KittiCalibration& c = ds.calibration();
  const Pose T_imu_velo = c.T_velo_imu.inverse();
  Json j = {{"path", args.dataset}, {"format", "kitti raw"}, {"drive", ds.drive_dir()}};
  json_time_span(j, first_time(ds), last_time(ds));
  j["scans"] = ds.scan_count();
  j["oxts_records"] = ds.oxts_count();
  j["points"] = {{"total", s.total}, {"min", s.smallest}, {"max", s.largest}};
  j["scan_conventions"] = io::KittiScanOptions().to_string();
  const Json T = {{"translation", {T_imu_velo.p.x(), T_imu_velo.p.y(), T_imu_velo.p.z()}},
                  {"rotation_xyzw", {T_imu_velo.q.x(), T_imu_velo.q.y(), T_imu_velo.q.z(), T_imu_velo.q.w()}}};
  j["calibration"] = {{"calib_time", c.calib_time}, {"R", c.R}, {"T", c.T}, {"T_imu_velo", T}};
  j["warnings"] = s.warnings;
  out << cli::json_text(j) << "\n";
}

void kitti_text(const InfoArgs& args, const io::KittiRawDataset& ds, const KittiSummary& s, std::ostream& out) {
  const io::KittiCalibration& c = ds.calibration();
  out << "path:      " << args.dataset << "\nformat:    kitti raw\ndrive:     " << ds.drive_dir() << "\n";
  out << "start:     " << first_time(ds).to_string() << "\nend:       " << last_time(ds).to_string() << "\n";
  out << "duration:  " << seconds_text(last_time(ds) - first_time(ds)) << "\n";
  out << "scans:     " << ds.scan_count() << " (velodyne_points, " << s.total << " points, " << s.smallest << " to "
      << s.largest << " per scan; " << io::KittiScanOptions().to_string() << ")\n";
  out << "oxts:      " << ds.oxts_count() << " records\n";
  char buf[256];
  std::snprintf(buf, sizeof(buf), "calib:     T_velo_imu R [%g %g %g; %g %g %g; %g %g %g] T [%g %g %g] (%s)\n", c.R[0],
                c.R[1], c.R[2], c.R[3], c.R[4], c.R[5], c.R[6], c.R[7], c.R[8], c.T[0], c.T[1], c.T[2],
                c.calib_time.c_str());
  out << buf;
  for (const std::string& w : s.warnings) out << "warning:   " << w << "\n";
}

}  // namespace

Status run_info(const InfoArgs& args, std::ostream& out) {
  if (!io::is_kitti_raw_path(args.dataset)) return bag_info(args, out);
  SLICT_ASSIGN_OR_RETURN(const io::KittiRawDataset ds, io::KittiRawDataset::open(args.dataset));
  SLICT_ASSIGN_OR_RETURN(const KittiSummary s, summarise(ds));
  if (args.json) {
    kitti_json(args, ds, s, out);
  } else {
    kitti_text(args, ds, s, out);
  }
  return ok_status();
}

}  // namespace slict::data
