// Type names of ros_msgs.hpp.
#include "slict/msgs/ros_msgs.hpp"

#include <string>

namespace slict::msgs {

bool is_pointcloud2_type(const std::string& type) { return type == kPointCloud2Ros1 || type == kPointCloud2Ros2; }
bool is_imu_type(const std::string& type) { return type == kImuRos1 || type == kImuRos2; }

}  // namespace slict::msgs
