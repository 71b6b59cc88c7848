slict_test(test_interfaces
  SOURCES test_time.cpp test_lie.cpp test_options.cpp
  DEPS slict_interfaces)
