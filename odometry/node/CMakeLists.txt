# slict_odometry_node: the odometry as a DDS component (odometry_component.hpp).
slict_library(slict_odometry_node
  SOURCES src/odometry_component.cpp
  PUBLIC_DEPS slict_odometry slict_dds)
set_target_properties(slict_odometry_node PROPERTIES EXPORT_NAME odometry_node)
