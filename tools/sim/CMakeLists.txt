# slict_sim_lib: worlds of analytic surfaces, platform trajectories, lidar and IMU models, and the
# sequence writer (bag or MCAP, ground truth, calibration). Not exported: a tool's library.
# slict_sim: the command-line tool (a thin main).
add_library(slict_sim_lib STATIC
  src/geometry.cpp
  src/world.cpp
  src/worlds.cpp
  src/path.cpp
  src/motion.cpp
  src/trajectory.cpp
  src/lidar.cpp
  src/imu.cpp
  src/scenario.cpp
  src/sequence.cpp
  src/cli.cpp
  src/keyframes.cpp)
target_include_directories(slict_sim_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(slict_sim_lib PUBLIC slict_interfaces slict_io slict_cli Eigen3::Eigen PRIVATE TBB::tbb)
slict_set_warnings(slict_sim_lib)

slict_executable(slict_sim SOURCES src/main.cpp DEPS slict_sim_lib TBB::tbb)
