# slict_msgs: the ROS message structs (PointCloud2, Imu), their CDR wire format, and the conversions to
# and from the core types (PointCloud2/Imu decoding with explicit sensor conventions, and the inverse).
# No file-format code: the bag readers (slict_io) and the DDS subscribers share it.
slict_library(slict_msgs
  SOURCES
    src/ros_msgs.cpp
    src/ros_msgs_cdr.cpp
    src/cdr_stream.cpp
    src/cloud_decode.cpp
    src/cloud_encode.cpp
    src/cloud_fields.cpp
    src/cloud_azimuth.cpp
  PUBLIC_DEPS slict_interfaces Eigen3::Eigen)
set_target_properties(slict_msgs PROPERTIES EXPORT_NAME msgs)
