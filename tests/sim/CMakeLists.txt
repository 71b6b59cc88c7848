slict_test(test_sim
  SOURCES test_trajectory.cpp test_geometry.cpp test_imu.cpp test_lidar.cpp
  DEPS slict_sim_lib slict_io)
