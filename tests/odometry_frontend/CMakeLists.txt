slict_test(test_odometry_frontend
  SOURCES test_sync.cpp test_imu_propagation.cpp test_pose_trajectory.cpp test_deskew.cpp test_frontend_options.cpp test_sync_random.cpp
  DEPS slict_odometry)
