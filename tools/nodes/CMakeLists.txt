# The component executables: slict_odometry, slict_map_server, slict_loop_server (one component each) and
# slict_container (several in one process). Their mains only parse arguments and start components.
add_library(slict_node_common STATIC src/node_common.cpp)
target_include_directories(slict_node_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(slict_node_common PUBLIC slict_app slict_odometry_node slict_map_server_node slict_loop_node
  slict_cli PRIVATE slict_mapping_io)
slict_set_warnings(slict_node_common)
foreach(_n map_server loop_server container)
  slict_executable(slict_${_n} SOURCES src/slict_${_n}_main.cpp DEPS slict_node_common)
endforeach()
# The library target slict_odometry exists: the executable's target has another name, the file is slict_odometry.
slict_executable(slict_odometry_bin SOURCES src/slict_odometry_main.cpp DEPS slict_node_common)
set_target_properties(slict_odometry_bin PROPERTIES OUTPUT_NAME slict_odometry)
