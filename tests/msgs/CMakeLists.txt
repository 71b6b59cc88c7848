# slict_msgs: PointCloud2/Imu decoding conventions and the inverse, azimuth times, plain CDR. The CDR
# tests share the synthetic messages of the ROS 2 bag tests (tests/io_ros2/fixture_values.hpp).
slict_test(test_msgs
  SOURCES test_cloud_decode.cpp test_azimuth.cpp test_cdr.cpp
  DEPS slict_msgs)
target_include_directories(test_msgs PRIVATE ${CMAKE_SOURCE_DIR}/tests/io_ros2)
