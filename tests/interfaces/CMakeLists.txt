slict_test(test_interfaces
  SOURCES test_time.cpp test_lie.cpp test_options.cpp test_correction.cpp test_trajectory_io.cpp
  DEPS slict_interfaces)
