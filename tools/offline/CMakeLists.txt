# slict_offline: the whole pipeline on a recorded dataset (library for the tests, thin main).
add_library(slict_offline_lib STATIC src/pipeline.cpp src/outputs.cpp src/loop_report.cpp src/mcap_output.cpp)
target_include_directories(slict_offline_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(slict_offline_lib PUBLIC slict_app slict_odometry slict_loop PRIVATE slict_io slict_eval_lib slict_mapping_io slict_cli
  slict_record_lib)
slict_set_warnings(slict_offline_lib)

slict_executable(slict_offline SOURCES src/slict_offline_main.cpp DEPS slict_offline_lib slict_cli)
