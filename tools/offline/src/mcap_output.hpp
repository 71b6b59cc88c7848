#pragma once
// slict_offline --mcap FILE: the run as ROS 2 messages in an MCAP file (profile ros2, ros2msg schemas, cdr),
// which Foxglove Studio opens and `ros2 bag play` plays, written with slict_record's writer. Topics, all
// stamped with the data's times (header stamps and log times alike):
//   /slict/odometry   nav_msgs/msg/Odometry      every scan's estimate when it was processed (odometry.tum),
//                                                 odom -> body, twist in the body frame
//   /tf               tf2_msgs/msg/TFMessage     odom -> body, the same poses
//   /tf_static        tf2_msgs/msg/TFMessage     map -> odom, identity (odometry.tum is in the map frame as
//                                                 the odometry knew it then), at the first scan
//   /slict/scan       sensor_msgs/msg/PointCloud2 every scan deskewed (eq. 6: IMU propagated back from the
//                                                 solved end state) into the body frame at the scan's end,
//                                                 fields x y z intensity t ring (the keyframe layout)
//   /slict/keyframes  slict_msgs/msg/Keyframe    the final keyframes (keyframes.tum poses), frame map
//   /slict/path       nav_msgs/msg/Path          the final trajectory (trajectory.tum), once, at its end
//   /slict/loop_edges nav_msgs/msg/Path          one per accepted loop: the matched keyframe's and the
//                                                 query keyframe's final poses, at the query's stamp
//   /slict/map        sensor_msgs/msg/PointCloud2 the final surfel map (the nodes map_surfels.ply holds):
//                                                 x y z (mean) normal_x normal_y normal_z planarity float32,
//                                                 count uint32, depth uint8; frame map, at the last scan
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "slict/mapping/surfel_map.hpp"
#include "slict/msgs/ros_msgs.hpp"
#include "slict/odometry/estimator.hpp"
#include "slict/odometry/imu_propagation.hpp"
#include "slict/odometry/sync.hpp"
#include "slict/offline/pipeline.hpp"

namespace slict::record {
class Ros2McapWriter;
}

namespace slict::offline {

class McapOutput {
 public:
  /// Creates the file and its channels. `gravity` (m/s^2) propagates the IMU for the deskew.
  static Result<std::unique_ptr<McapOutput>> create(const std::string& path, double gravity);
  ~McapOutput();
  McapOutput(const McapOutput&) = delete;
  McapOutput& operator=(const McapOutput&) = delete;

  /// A bundle handed to the estimator: kept until the report of its scan.
  void add_bundle(const odometry::ScanBundle& bundle);
  /// Reports of process() / finish(): each scan's odometry, tf and deskewed scan.
  Status add_reports(const std::vector<odometry::ScanReport>& reports);
  /// At the end: the final trajectory, keyframes, loop edges and map; finishes the file.
  Status finish(const std::vector<StampedPose>& trajectory, const std::vector<Keyframe>& keyframes,
                const LoopSummary& loops, const mapping::SurfelMap& map);

 private:
  McapOutput() = default;
  Status write_scan(const odometry::ScanReport& report, const odometry::ScanBundle& bundle);

  std::unique_ptr<record::Ros2McapWriter> writer_;
  odometry::PropagationOptions propagation_;
  std::deque<odometry::ScanBundle> bundles_;
  int odometry_ = 0, tf_ = 0, tf_static_ = 0, scan_ = 0, keyframes_ = 0, path_ = 0, loop_edges_ = 0, map_ = 0;
  bool static_written_ = false;
  Time last_stamp_;
};

/// The final surfel map as a PointCloud2 (layout above): nodes with at least `min_points` points.
msgs::PointCloud2Msg surfel_map_cloud(const mapping::SurfelMap& map, int min_points, Time stamp);

}  // namespace slict::offline
