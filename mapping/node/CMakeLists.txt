# slict_map_server_node: the map server as a DDS component (map_server_component.hpp).
slict_library(slict_map_server_node
  SOURCES src/map_server_component.cpp src/map_services.cpp
  PUBLIC_DEPS slict_mapping slict_mapping_io slict_dds)
set_target_properties(slict_map_server_node PROPERTIES EXPORT_NAME map_server_node)
