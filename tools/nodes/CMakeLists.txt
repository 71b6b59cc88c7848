# The component executables: slict_odometry, slict_map_server, slict_loop_server (one component each) and
# slict_container (several in one process), and the map server's client slict_map_client. Their mains only parse arguments and start components.
find_package(nlohmann_json REQUIRED)
add_library(slict_node_common STATIC src/node_common.cpp)
target_include_directories(slict_node_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(slict_node_common PUBLIC slict_app slict_odometry_node slict_map_server_node slict_loop_node
  slict_cli PRIVATE slict_mapping_io)
slict_set_warnings(slict_node_common)
foreach(_n map_server loop_server container)
  slict_executable(slict_${_n} SOURCES src/slict_${_n}_main.cpp DEPS slict_node_common)
endforeach()
# slict_map_client: the map server's services from the command line (its reply decoding is fuzzed: tools/fuzz).
add_library(slict_map_client_lib STATIC src/map_client.cpp)
target_link_libraries(slict_map_client_lib PUBLIC slict_node_common slict_mapping_io nlohmann_json::nlohmann_json)
slict_set_warnings(slict_map_client_lib)
slict_executable(slict_map_client SOURCES src/slict_map_client_main.cpp DEPS slict_map_client_lib)
# The library target slict_odometry exists: the executable's target has another name, the file is slict_odometry.
slict_executable(slict_odometry_bin SOURCES src/slict_odometry_main.cpp DEPS slict_node_common)
set_target_properties(slict_odometry_bin PROPERTIES OUTPUT_NAME slict_odometry)
