#pragma once
// The IDL types (slict_idl, generated C) that slict_dds endpoints carry, each with its topic descriptor.
#include "slict_idl/builtin_interfaces.h"
#include "slict_idl/geometry_msgs.h"
#include "slict_idl/nav_msgs.h"
#include "slict_idl/sensor_msgs.h"
#include "slict_idl/slict_msgs.h"
#include "slict_idl/std_msgs.h"
#include "slict_idl/tf2_msgs.h"

namespace slict::dds {

using PointCloud2Dds = sensor_msgs_msg_dds__PointCloud2_;
using ImuDds = sensor_msgs_msg_dds__Imu_;
using OdometryDds = nav_msgs_msg_dds__Odometry_;
using PathDds = nav_msgs_msg_dds__Path_;
using TFMessageDds = tf2_msgs_msg_dds__TFMessage_;
using KeyframeDds = slict_msgs_msg_dds__Keyframe_;
using CorrectionDds = slict_msgs_msg_dds__Correction_;
using KeyframeAckDds = slict_msgs_msg_dds__KeyframeAck_;
using GetMapStatsRequestDds = slict_msgs_srv_dds__GetMapStats_Request_;
using GetMapStatsResponseDds = slict_msgs_srv_dds__GetMapStats_Response_;
using ExportMapRequestDds = slict_msgs_srv_dds__ExportMap_Request_;
using ExportMapResponseDds = slict_msgs_srv_dds__ExportMap_Response_;
using QuerySurfelsRequestDds = slict_msgs_srv_dds__QuerySurfels_Request_;
using QuerySurfelsResponseDds = slict_msgs_srv_dds__QuerySurfels_Response_;
using AssociateRequestDds = slict_msgs_srv_dds__Associate_Request_;
using AssociateResponseDds = slict_msgs_srv_dds__Associate_Response_;
using GetRegionRequestDds = slict_msgs_srv_dds__GetRegion_Request_;
using GetRegionResponseDds = slict_msgs_srv_dds__GetRegion_Response_;

/// TypeSupport<T>::descriptor(): the idlc topic descriptor of T.
template <class T>
struct TypeSupport;

#define SLICT_DDS_TYPE(T, DESC)                                                      \
  template <>                                                                        \
  struct TypeSupport<T> {                                                            \
    static const dds_topic_descriptor_t* descriptor() { return &DESC; }              \
  }

SLICT_DDS_TYPE(PointCloud2Dds, sensor_msgs_msg_dds__PointCloud2__desc);
SLICT_DDS_TYPE(ImuDds, sensor_msgs_msg_dds__Imu__desc);
SLICT_DDS_TYPE(OdometryDds, nav_msgs_msg_dds__Odometry__desc);
SLICT_DDS_TYPE(PathDds, nav_msgs_msg_dds__Path__desc);
SLICT_DDS_TYPE(TFMessageDds, tf2_msgs_msg_dds__TFMessage__desc);
SLICT_DDS_TYPE(KeyframeDds, slict_msgs_msg_dds__Keyframe__desc);
SLICT_DDS_TYPE(CorrectionDds, slict_msgs_msg_dds__Correction__desc);
SLICT_DDS_TYPE(KeyframeAckDds, slict_msgs_msg_dds__KeyframeAck__desc);
SLICT_DDS_TYPE(GetMapStatsRequestDds, slict_msgs_srv_dds__GetMapStats_Request__desc);
SLICT_DDS_TYPE(GetMapStatsResponseDds, slict_msgs_srv_dds__GetMapStats_Response__desc);
SLICT_DDS_TYPE(ExportMapRequestDds, slict_msgs_srv_dds__ExportMap_Request__desc);
SLICT_DDS_TYPE(ExportMapResponseDds, slict_msgs_srv_dds__ExportMap_Response__desc);
SLICT_DDS_TYPE(QuerySurfelsRequestDds, slict_msgs_srv_dds__QuerySurfels_Request__desc);
SLICT_DDS_TYPE(QuerySurfelsResponseDds, slict_msgs_srv_dds__QuerySurfels_Response__desc);
SLICT_DDS_TYPE(AssociateRequestDds, slict_msgs_srv_dds__Associate_Request__desc);
SLICT_DDS_TYPE(AssociateResponseDds, slict_msgs_srv_dds__Associate_Response__desc);
SLICT_DDS_TYPE(GetRegionRequestDds, slict_msgs_srv_dds__GetRegion_Request__desc);
SLICT_DDS_TYPE(GetRegionResponseDds, slict_msgs_srv_dds__GetRegion_Response__desc);

#undef SLICT_DDS_TYPE

/// The DDS topic of a ROS 2 topic name: "/slict/keyframes" -> "rt/slict/keyframes" (rmw_cyclonedds).
std::string ros_topic(const std::string& ros_name);

}  // namespace slict::dds
