# slict_loop_node: the loop server as a DDS component (loop_component.hpp).
slict_library(slict_loop_node
  SOURCES src/loop_component.cpp
  PUBLIC_DEPS slict_loop slict_dds
  PRIVATE_DEPS slict_mapping_io)
set_target_properties(slict_loop_node PROPERTIES EXPORT_NAME loop_node)
