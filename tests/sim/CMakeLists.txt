slict_test(test_sim
  SOURCES test_trajectory.cpp test_geometry.cpp test_imu.cpp test_lidar.cpp test_sequence.cpp test_cli.cpp
    test_fleet.cpp
  DEPS slict_sim_lib slict_io TBB::tbb)
add_dependencies(test_sim slict_sim)
target_compile_definitions(test_sim PRIVATE SLICT_SIM_BINARY="$<TARGET_FILE:slict_sim>")
if(TARGET slict_data)
  add_dependencies(test_sim slict_data)
  target_compile_definitions(test_sim PRIVATE SLICT_DATA_BINARY="$<TARGET_FILE:slict_data>")
endif()
