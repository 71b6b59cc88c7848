#include "slict/dds/convert.hpp"

#include <cmath>

namespace slict::dds {
namespace {

char* c_str(const std::string& s) { return const_cast<char*>(s.c_str()); }

bool finite(double v) { return std::isfinite(v); }

}  // namespace

builtin_interfaces_msg_dds__Time_ to_dds(Time t) {
  const int64_t ns = t.ns();
  int64_t sec = ns / 1000000000;
  int64_t nsec = ns % 1000000000;
  if (nsec < 0) {
    nsec += 1000000000;
    --sec;
  }
  builtin_interfaces_msg_dds__Time_ out{};
  out.sec = static_cast<int32_t>(sec);
  out.nanosec = static_cast<uint32_t>(nsec);
  return out;
}

Time from_dds(const builtin_interfaces_msg_dds__Time_& t) { return Time::from_sec_nsec(t.sec, t.nanosec); }

geometry_msgs_msg_dds__Pose_ to_dds(const Pose& T) {
  geometry_msgs_msg_dds__Pose_ out{};
  out.position = {T.p.x(), T.p.y(), T.p.z()};
  out.orientation = {T.q.x(), T.q.y(), T.q.z(), T.q.w()};
  return out;
}

Result<Pose> from_dds(const geometry_msgs_msg_dds__Pose_& pose, const char* what) {
  const auto& p = pose.position;
  const auto& q = pose.orientation;
  if (!finite(p.x) || !finite(p.y) || !finite(p.z) || !finite(q.x) || !finite(q.y) || !finite(q.z) || !finite(q.w)) {
    return make_error(ErrorCode::kCorrupt, std::string(what) + ": pose has a NaN or infinite value");
  }
  const Eigen::Quaterniond quat(q.w, q.x, q.y, q.z);
  if (std::abs(quat.norm() - 1.0) > 1e-3) {
    return make_error(ErrorCode::kCorrupt, std::string(what) + ": orientation quaternion has norm " +
                                               std::to_string(quat.norm()) + ", not 1");
  }
  return Pose(quat, Eigen::Vector3d(p.x, p.y, p.z));
}

msgs::PointCloud2Msg from_dds(const PointCloud2Dds& m) {
  msgs::PointCloud2Msg out = layout_of(m);
  const std::span<const uint8_t> bytes = cloud_bytes(m);
  out.data.assign(bytes.begin(), bytes.end());
  return out;
}

std::span<const uint8_t> cloud_bytes(const PointCloud2Dds& m) {
  if (m.data._length == 0 || m.data._buffer == nullptr) return {};
  return {m.data._buffer, m.data._length};
}

msgs::PointCloud2Msg layout_of(const PointCloud2Dds& m) {
  msgs::PointCloud2Msg out;
  out.header.stamp = from_dds(m.header.stamp);
  out.header.frame_id = m.header.frame_id ? m.header.frame_id : "";
  out.height = m.height;
  out.width = m.width;
  out.fields.reserve(m.fields._length);
  for (uint32_t i = 0; i < m.fields._length; ++i) {
    const auto& f = m.fields._buffer[i];
    out.fields.push_back(msgs::PointFieldMsg{f.name ? f.name : "", f.offset, f.datatype, f.count});
  }
  out.is_bigendian = m.is_bigendian;
  out.point_step = m.point_step;
  out.row_step = m.row_step;
  out.is_dense = m.is_dense;
  return out;
}

msgs::ImuMsg from_dds(const ImuDds& m) {
  msgs::ImuMsg out;
  out.header.stamp = from_dds(m.header.stamp);
  out.header.frame_id = m.header.frame_id ? m.header.frame_id : "";
  out.orientation[0] = m.orientation.x;
  out.orientation[1] = m.orientation.y;
  out.orientation[2] = m.orientation.z;
  out.orientation[3] = m.orientation.w;
  out.angular_velocity[0] = m.angular_velocity.x;
  out.angular_velocity[1] = m.angular_velocity.y;
  out.angular_velocity[2] = m.angular_velocity.z;
  out.linear_acceleration[0] = m.linear_acceleration.x;
  out.linear_acceleration[1] = m.linear_acceleration.y;
  out.linear_acceleration[2] = m.linear_acceleration.z;
  for (int i = 0; i < 9; ++i) {
    out.orientation_covariance[i] = m.orientation_covariance[i];
    out.angular_velocity_covariance[i] = m.angular_velocity_covariance[i];
    out.linear_acceleration_covariance[i] = m.linear_acceleration_covariance[i];
  }
  return out;
}

PointCloud2View::PointCloud2View(const msgs::PointCloud2Msg& m) {
  fields_.reserve(m.fields.size());
  for (const auto& f : m.fields) fields_.push_back({c_str(f.name), f.offset, f.datatype, f.count});
  msg_.header.stamp = to_dds(m.header.stamp);
  msg_.header.frame_id = c_str(m.header.frame_id);
  msg_.height = m.height;
  msg_.width = m.width;
  msg_.fields._length = msg_.fields._maximum = static_cast<uint32_t>(fields_.size());
  msg_.fields._buffer = fields_.data();
  msg_.fields._release = false;
  msg_.is_bigendian = m.is_bigendian;
  msg_.point_step = m.point_step;
  msg_.row_step = m.row_step;
  msg_.data._length = msg_.data._maximum = static_cast<uint32_t>(m.data.size());
  msg_.data._buffer = const_cast<uint8_t*>(m.data.data());
  msg_.data._release = false;
  msg_.is_dense = m.is_dense;
}

ImuDds to_dds(const msgs::ImuMsg& m) {
  ImuDds out{};
  out.header.stamp = to_dds(m.header.stamp);
  out.header.frame_id = c_str(m.header.frame_id);
  out.orientation = {m.orientation[0], m.orientation[1], m.orientation[2], m.orientation[3]};
  out.angular_velocity = {m.angular_velocity[0], m.angular_velocity[1], m.angular_velocity[2]};
  out.linear_acceleration = {m.linear_acceleration[0], m.linear_acceleration[1], m.linear_acceleration[2]};
  for (int i = 0; i < 9; ++i) {
    out.orientation_covariance[i] = m.orientation_covariance[i];
    out.angular_velocity_covariance[i] = m.angular_velocity_covariance[i];
    out.linear_acceleration_covariance[i] = m.linear_acceleration_covariance[i];
  }
  return out;
}

OdometryView::OdometryView(Time stamp, const Pose& T_odom_body, const Eigen::Vector3d& v_odom,
                           const Eigen::Vector3d& w_body, std::string odom, std::string body)
    : odom_frame(std::move(odom)), body_frame(std::move(body)) {
  msg.header.stamp = to_dds(stamp);
  msg.header.frame_id = c_str(odom_frame);
  msg.child_frame_id = c_str(body_frame);
  msg.pose.pose = to_dds(T_odom_body);
  const Eigen::Vector3d v_body = T_odom_body.q.conjugate() * v_odom;
  msg.twist.twist.linear = {v_body.x(), v_body.y(), v_body.z()};
  msg.twist.twist.angular = {w_body.x(), w_body.y(), w_body.z()};
}

std::string to_string(Acknowledger a) {
  switch (a) {
    case Acknowledger::kMapServer:
      return "map server";
    case Acknowledger::kLoopServer:
      return "loop server";
  }
  return "acknowledger " + std::to_string(static_cast<unsigned>(a));
}

KeyframeAckDds keyframe_ack(uint32_t robot, uint64_t keyframe_id, uint64_t stored, Acknowledger by) {
  KeyframeAckDds a{};
  a.robot_id = robot;
  a.keyframe_id = keyframe_id;
  a.stored = stored;
  a.acknowledger = static_cast<uint8_t>(by);
  return a;
}

Result<StampedPose> odometry_pose(const OdometryDds& msg) {
  SLICT_ASSIGN_OR_RETURN(Pose T, from_dds(msg.pose.pose, "odometry"));
  return StampedPose{from_dds(msg.header.stamp), T};
}

TransformView::TransformView(Time stamp, const Pose& T, std::string parent_frame, std::string child_frame)
    : parent(std::move(parent_frame)), child(std::move(child_frame)) {
  transform.header.stamp = to_dds(stamp);
  transform.header.frame_id = c_str(parent);
  transform.child_frame_id = c_str(child);
  transform.transform.translation = {T.p.x(), T.p.y(), T.p.z()};
  transform.transform.rotation = {T.q.x(), T.q.y(), T.q.z(), T.q.w()};
  msg.transforms._length = msg.transforms._maximum = 1;
  msg.transforms._buffer = &transform;
  msg.transforms._release = false;
}

PathView::PathView(const std::vector<StampedPose>& in, std::string frame_name) : frame(std::move(frame_name)) {
  poses.reserve(in.size());
  for (const StampedPose& p : in) {
    geometry_msgs_msg_dds__PoseStamped_ ps{};
    ps.header.stamp = to_dds(p.stamp);
    ps.header.frame_id = c_str(frame);
    ps.pose = to_dds(p.pose);
    poses.push_back(ps);
  }
  msg.header.stamp = to_dds(in.empty() ? Time() : in.back().stamp);
  msg.header.frame_id = c_str(frame);
  msg.poses._length = msg.poses._maximum = static_cast<uint32_t>(poses.size());
  msg.poses._buffer = poses.data();
  msg.poses._release = false;
}

CorrectionView::CorrectionView(const Correction& c, Time stamp, std::string frame_name) : frame(std::move(frame_name)) {
  poses.reserve(c.poses.size());
  for (const KeyframePose& kp : c.poses) poses.push_back({kp.id, to_dds(kp.T_world_body)});
  msg.header.stamp = to_dds(stamp);
  msg.header.frame_id = c_str(frame);
  msg.robot_id = c.robot_id;
  msg.correction_id = c.sequence;
  msg.frame.epoch = c.epoch;
  msg.frame.t_first_epoch = to_dds(c.T_first_epoch);
  msg.t_world_epoch = to_dds(c.T_world_epoch);
  msg.poses._length = msg.poses._maximum = static_cast<uint32_t>(poses.size());
  msg.poses._buffer = poses.data();
  msg.poses._release = false;
}

Result<Correction> from_dds(const CorrectionDds& m) {
  Correction c;
  c.robot_id = m.robot_id;
  c.sequence = m.correction_id;
  c.epoch = m.frame.epoch;
  SLICT_ASSIGN_OR_RETURN(c.T_first_epoch, from_dds(m.frame.t_first_epoch, "correction frame"));
  SLICT_ASSIGN_OR_RETURN(c.T_world_epoch, from_dds(m.t_world_epoch, "correction t_world_epoch"));
  c.poses.reserve(m.poses._length);
  for (uint32_t i = 0; i < m.poses._length; ++i) {
    SLICT_ASSIGN_OR_RETURN(Pose T, from_dds(m.poses._buffer[i].pose, "correction keyframe pose"));
    c.poses.push_back(KeyframePose{m.poses._buffer[i].keyframe_id, T});
  }
  SLICT_RETURN_IF_ERROR(validate(c));
  return c;
}

}  // namespace slict::dds
