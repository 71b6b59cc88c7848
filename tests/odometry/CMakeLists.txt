slict_test(test_odometry_factors
  SOURCES test_preintegration.cpp test_factors.cpp test_marginalization.cpp
  DEPS slict_odometry)
