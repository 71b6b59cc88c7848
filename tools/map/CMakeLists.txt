# slict_map: builds a surfel map from scans with known poses (KITTI raw + trajectory, or a folder of
# PCD/PLY scans + poses), prints statistics and writes the exports.
slict_executable(slict_map
  SOURCES src/slict_map_main.cpp src/map_tool.cpp src/map_inputs.cpp
  DEPS slict_mapping slict_mapping_io slict_io slict_app slict_interfaces slict_cli)
