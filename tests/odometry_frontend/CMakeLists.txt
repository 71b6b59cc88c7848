slict_test(test_odometry_frontend
  SOURCES test_sync.cpp test_imu_propagation.cpp test_pose_trajectory.cpp test_deskew.cpp test_frontend_options.cpp test_sync_random.cpp
  test_clock_steps.cpp test_resend_policy.cpp
  DEPS slict_odometry)
# test_clock_steps.cpp, test_resend_policy.cpp: slict_odometry's ClockSteps, PublicationOrder and re-send policy (header-only,
# in the node's sources).
target_include_directories(test_odometry_frontend PRIVATE ${CMAKE_SOURCE_DIR}/odometry/node/src)
