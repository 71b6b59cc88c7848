# slict_record: DDS topics into an MCAP file (ros2 profile), as `ros2 bag record` would. Its library holds the
# ROS 2 MCAP writer slict_offline --mcap shares (src/ros2_mcap.hpp).
add_library(slict_record_lib STATIC src/record_types.cpp src/recorder.cpp src/ros2_mcap.cpp)
target_include_directories(slict_record_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(slict_record_lib PUBLIC slict_dds slict_io)
slict_set_warnings(slict_record_lib)
slict_executable(slict_record SOURCES src/slict_record_main.cpp DEPS slict_record_lib slict_cli)
