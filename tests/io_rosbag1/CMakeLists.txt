# ROS 1 bag reader/writer and ROS 1 message serialisation. The python3-rosbag cross-checks run
# /usr/bin/python3 with rosbag_fixture.py and skip only when it cannot import rosbag.
slict_test(test_io_rosbag1
  SOURCES test_ros1_msgs.cpp test_rosbag1_roundtrip.cpp test_rosbag1_python.cpp test_rosbag1_damage.cpp
  DEPS slict_io)
