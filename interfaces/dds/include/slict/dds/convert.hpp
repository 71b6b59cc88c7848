#pragma once
// Conversions between the IDL types (slict_idl) and slict's types. Incoming messages are checked: a bad
// sample is an error naming what is wrong (components count and report it), never a crash.
//
// Outgoing messages are built as "views": the C struct points into storage the view owns (strings, point
// data), so a view must outlive the write() of its msg().
#include <span>
#include <string>
#include <vector>

#include "slict/dds/types.hpp"
#include "slict/interfaces/correction.hpp"
#include "slict/interfaces/pose.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/msgs/ros_msgs.hpp"

namespace slict::dds {

builtin_interfaces_msg_dds__Time_ to_dds(Time t);
Time from_dds(const builtin_interfaces_msg_dds__Time_& t);
geometry_msgs_msg_dds__Pose_ to_dds(const Pose& T);
/// Fails on a non-finite value or a quaternion whose norm is not within 1e-3 of 1 (then normalised).
Result<Pose> from_dds(const geometry_msgs_msg_dds__Pose_& pose, const char* what);

/// PointCloud2 -> slict_msgs' plain message (the data is copied), for msgs::decode_cloud.
msgs::PointCloud2Msg from_dds(const PointCloud2Dds& msg);
/// Everything of a PointCloud2 but its data, which stays where it is: decode_cloud(layout_of(m),
/// cloud_bytes(m), ...) decodes from the sample's own buffer (it must outlive the call: a loaned sample).
msgs::PointCloud2Msg layout_of(const PointCloud2Dds& msg);
std::span<const uint8_t> cloud_bytes(const PointCloud2Dds& msg);
/// Imu -> plain message.
msgs::ImuMsg from_dds(const ImuDds& msg);

/// A PointCloud2Dds over a plain message (data not copied; `msg` must outlive the view).
class PointCloud2View {
 public:
  explicit PointCloud2View(const msgs::PointCloud2Msg& msg);
  PointCloud2View(const PointCloud2View&) = delete;
  PointCloud2View& operator=(const PointCloud2View&) = delete;
  const PointCloud2Dds& msg() const { return msg_; }

 private:
  std::vector<sensor_msgs_msg_dds__PointField_> fields_;
  PointCloud2Dds msg_{};
};

/// An Imu message over a plain message (frame_id not copied).
ImuDds to_dds(const msgs::ImuMsg& msg);

/// nav_msgs/Odometry of a body pose and velocity (twist in the body frame, REP 105), frames named.
struct OdometryView {
  OdometryView(Time stamp, const Pose& T_odom_body, const Eigen::Vector3d& v_odom, const Eigen::Vector3d& w_body,
               std::string odom_frame, std::string body_frame);
  OdometryView(const OdometryView&) = delete;
  OdometryView& operator=(const OdometryView&) = delete;
  std::string odom_frame, body_frame;
  OdometryDds msg{};
};
/// The pose of an Odometry message (errors on non-finite values).
Result<StampedPose> odometry_pose(const OdometryDds& msg);

/// KeyframeAck_::acknowledger: the server that acknowledged a keyframe (0 is no server: a sample whose sender
/// did not say).
enum class Acknowledger : uint8_t { kMapServer = 1, kLoopServer = 2 };
/// "map server" or "loop server"; "acknowledger <n>" for another value.
std::string to_string(Acknowledger a);
/// A keyframe acknowledgement: `stored` keyframes of `robot` held by `by` (slict_msgs.idl, KeyframeAck_).
KeyframeAckDds keyframe_ack(uint32_t robot, uint64_t keyframe_id, uint64_t stored, Acknowledger by);

/// tf2_msgs/TFMessage with one transform parent -> child.
struct TransformView {
  TransformView(Time stamp, const Pose& T_parent_child, std::string parent, std::string child);
  TransformView(const TransformView&) = delete;
  TransformView& operator=(const TransformView&) = delete;
  std::string parent, child;
  geometry_msgs_msg_dds__TransformStamped_ transform{};
  TFMessageDds msg{};
};

/// nav_msgs/Path of stamped poses.
struct PathView {
  PathView(const std::vector<StampedPose>& poses, std::string frame);
  PathView(const PathView&) = delete;
  PathView& operator=(const PathView&) = delete;
  std::string frame;
  std::vector<geometry_msgs_msg_dds__PoseStamped_> poses;
  PathDds msg{};
};

/// Correction <-> slict_msgs/Correction. from_dds validates it (interfaces/correction.hpp).
struct CorrectionView {
  CorrectionView(const Correction& c, Time stamp, std::string frame);
  CorrectionView(const CorrectionView&) = delete;
  CorrectionView& operator=(const CorrectionView&) = delete;
  std::string frame;
  std::vector<slict_msgs_msg_dds__KeyframePose_> poses;
  CorrectionDds msg{};
};
Result<Correction> from_dds(const CorrectionDds& msg);

}  // namespace slict::dds
