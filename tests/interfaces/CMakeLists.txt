slict_test(test_interfaces
  SOURCES test_time.cpp test_lie.cpp test_options.cpp test_correction.cpp
  DEPS slict_interfaces)
