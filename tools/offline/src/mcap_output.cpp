#include "mcap_output.hpp"

#include <algorithm>
#include <cstring>
#include <map>

#include "ros2_mcap.hpp"
#include "slict/dds/convert.hpp"
#include "slict/dds/keyframe_codec.hpp"
#include "slict/msgs/cdr.hpp"
#include "slict/mapping/map_export.hpp"
#include "slict/odometry/deskew.hpp"

namespace slict::offline {
namespace {

constexpr const char* kMap = "map";
constexpr const char* kOdom = "odom";
constexpr const char* kBody = "body";

template <class T>
void put(uint8_t* d, T v) {
  std::memcpy(d, &v, sizeof(T));
}

/// The body-frame angular velocity at the end of the scan: the bundle's last gyro sample, less the bias.
Eigen::Vector3d angular_velocity(const odometry::ScanBundle& bundle, const odometry::NavState& state) {
  if (bundle.imu.empty()) return Eigen::Vector3d::Zero();
  return bundle.imu.back().gyro - state.bias_gyro;
}

}  // namespace

msgs::PointCloud2Msg surfel_map_cloud(const mapping::SurfelMap& map, int min_points, Time stamp) {
  constexpr uint32_t kStep = 36;  // 7 float32, a uint32, a uint8 and 3 bytes of padding
  msgs::PointCloud2Msg m;
  m.header.stamp = stamp;
  m.header.frame_id = kMap;
  const char* names[] = {"x", "y", "z", "normal_x", "normal_y", "normal_z", "planarity"};
  for (uint32_t i = 0; i < 7; ++i) m.fields.push_back({names[i], 4 * i, msgs::PointFieldMsg::kFloat32, 1});
  m.fields.push_back({"count", 28, msgs::PointFieldMsg::kUint32, 1});
  m.fields.push_back({"depth", 32, msgs::PointFieldMsg::kUint8, 1});
  m.point_step = kStep;
  m.is_dense = true;
  mapping::SurfelExportOptions select;  // as map_surfels.ply
  select.min_points = min_points;
  for (const Surfel& s : mapping::select_surfels(map, select)) {
    const size_t at = m.data.size();
    m.data.resize(at + kStep, 0);
    uint8_t* d = &m.data[at];
    const double values[7] = {s.mean.x(), s.mean.y(), s.mean.z(), s.normal.x(), s.normal.y(), s.normal.z(), s.planarity};
    for (size_t i = 0; i < 7; ++i) put<float>(d + 4 * i, static_cast<float>(values[i]));
    put<uint32_t>(d + 28, s.count);
    put<uint8_t>(d + 32, static_cast<uint8_t>(s.depth));
  }
  m.width = static_cast<uint32_t>(m.data.size() / kStep);
  m.row_step = m.width * kStep;
  return m;
}

Result<std::unique_ptr<McapOutput>> McapOutput::create(const std::string& path, double gravity) {
  std::unique_ptr<McapOutput> o(new McapOutput());
  auto writer = record::Ros2McapWriter::create(path);
  if (!writer.ok()) return writer.error().wrap("--mcap");
  o->writer_ = std::move(*writer);
  o->propagation_.gravity = gravity;
  record::Ros2McapWriter& w = *o->writer_;
  SLICT_ASSIGN_OR_RETURN(o->odometry_, w.add_topic("/slict/odometry", "nav_msgs/msg/Odometry"));
  SLICT_ASSIGN_OR_RETURN(o->tf_, w.add_topic("/tf", "tf2_msgs/msg/TFMessage"));
  SLICT_ASSIGN_OR_RETURN(o->tf_static_, w.add_topic("/tf_static", "tf2_msgs/msg/TFMessage"));
  SLICT_ASSIGN_OR_RETURN(o->scan_, w.add_topic("/slict/scan", "sensor_msgs/msg/PointCloud2"));
  SLICT_ASSIGN_OR_RETURN(o->keyframes_, w.add_topic("/slict/keyframes", "slict_msgs/msg/Keyframe"));
  SLICT_ASSIGN_OR_RETURN(o->path_, w.add_topic("/slict/path", "nav_msgs/msg/Path"));
  SLICT_ASSIGN_OR_RETURN(o->loop_edges_, w.add_topic("/slict/loop_edges", "nav_msgs/msg/Path"));
  SLICT_ASSIGN_OR_RETURN(o->map_, w.add_topic("/slict/map", "sensor_msgs/msg/PointCloud2"));
  return o;
}

McapOutput::~McapOutput() = default;

void McapOutput::add_bundle(const odometry::ScanBundle& bundle) { bundles_.push_back(bundle); }

Status McapOutput::add_reports(const std::vector<odometry::ScanReport>& reports) {
  for (const odometry::ScanReport& r : reports) {
    while (!bundles_.empty() && bundles_.front().index < r.index) bundles_.pop_front();
    if (bundles_.empty() || bundles_.front().index != r.index) {
      return make_error(ErrorCode::kFailed, "--mcap: no bundle kept for scan " + std::to_string(r.index));
    }
    if (!r.initialising && !r.skipped) SLICT_RETURN_IF_ERROR(write_scan(r, bundles_.front()));
    bundles_.pop_front();
  }
  return ok_status();
}

Status McapOutput::write_scan(const odometry::ScanReport& r, const odometry::ScanBundle& bundle) {
  const Time t = r.state.stamp;
  const Pose T = r.state.T_world_body();
  if (!static_written_) {
    const dds::TransformView map_odom(t, Pose(), kMap, kOdom);
    SLICT_RETURN_IF_ERROR(writer_->write_sample(tf_static_, t, &map_odom.msg));
    static_written_ = true;
  }
  const dds::OdometryView odom(t, T, r.state.v_world, angular_velocity(bundle, r.state), kOdom, kBody);
  SLICT_RETURN_IF_ERROR(writer_->write_sample(odometry_, t, &odom.msg));
  const dds::TransformView tf(t, T, kOdom, kBody);
  SLICT_RETURN_IF_ERROR(writer_->write_sample(tf_, t, &tf.msg));
  last_stamp_ = t;
  if (bundle.imu.empty() || bundle.points_body.empty()) return ok_status();
  // eq. (6) with the IMU propagated back from the solved end state over the scan, into the body at its end.
  auto propagated = odometry::propagate_backward(r.state, bundle.imu, bundle.t_start, propagation_);
  if (!propagated.ok()) return propagated.error().wrap("--mcap: deskewing scan " + std::to_string(r.index));
  auto deskewed = odometry::deskew_to_reference(bundle.points_body, propagated->T_world_body, t, {});
  if (!deskewed.ok()) return deskewed.error().wrap("--mcap: deskewing scan " + std::to_string(r.index));
  msgs::PointCloud2Msg cloud = dds::keyframe_cloud_msg(deskewed->cloud);
  cloud.header.stamp = t;
  cloud.header.frame_id = kBody;
  return writer_->write_cdr(scan_, t, msgs::encode_pointcloud2_cdr(cloud));
}

Status McapOutput::finish(const std::vector<StampedPose>& trajectory, const std::vector<Keyframe>& keyframes,
                          const LoopSummary& loops, const mapping::SurfelMap& map) {
  std::map<uint64_t, const Keyframe*> by_id;
  for (const Keyframe& kf : keyframes) {
    by_id[kf.id] = &kf;
    auto view = dds::KeyframeView::create(kf, kMap);
    if (!view.ok()) return view.error().wrap("--mcap");
    SLICT_RETURN_IF_ERROR(writer_->write_sample(keyframes_, kf.stamp, &(*view)->msg));
  }
  if (!trajectory.empty()) {
    const dds::PathView path(trajectory, kMap);
    SLICT_RETURN_IF_ERROR(writer_->write_sample(path_, trajectory.back().stamp, &path.msg));
    last_stamp_ = std::max(last_stamp_, trajectory.back().stamp);
  }
  for (const LoopSummary::Loop& l : loops.loops) {
    const auto match = by_id.find(l.match_id);
    const auto query = by_id.find(l.query_id);
    if (match == by_id.end() || query == by_id.end()) {
      return make_error(ErrorCode::kFailed, "--mcap: loop " + std::to_string(l.query_id) + " -> " +
                                                std::to_string(l.match_id) + " names a keyframe the run does not have");
    }
    const std::vector<StampedPose> edge = {{match->second->stamp, match->second->T_world_body},
                                           {query->second->stamp, query->second->T_world_body}};
    const dds::PathView path(edge, kMap);
    SLICT_RETURN_IF_ERROR(writer_->write_sample(loop_edges_, l.query_stamp, &path.msg));
  }
  const msgs::PointCloud2Msg cloud = surfel_map_cloud(map, map.options().association.min_points, last_stamp_);
  SLICT_RETURN_IF_ERROR(writer_->write_cdr(map_, last_stamp_, msgs::encode_pointcloud2_cdr(cloud)));
  return writer_->close();
}

}  // namespace slict::offline
