# slict_interfaces: core types, Lie-group helpers, typed options (+ their YAML front-end), the TUM/KITTI
# trajectory text of StampedPose.
slict_library(slict_interfaces
  SOURCES
    src/time.cpp
    src/status.cpp
    src/pose.cpp
    src/correction.cpp
    src/lie.cpp
    src/options.cpp
    src/options_yaml.cpp
    src/sensors.cpp
    src/trajectory_io.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp)
set_target_properties(slict_interfaces PROPERTIES EXPORT_NAME interfaces)

# slict_msgs: the ROS message structs, their CDR and the PointCloud2/Imu decoding (interfaces/msgs).
add_subdirectory(msgs)
# The ROS 2-layout IDL (slict_idl), and the DDS transport over Cyclone's C API (slict_dds).
add_subdirectory(idl ${CMAKE_CURRENT_BINARY_DIR}/slict_idl)
add_subdirectory(dds)
