# slict_play: a recorded dataset onto DDS topics (ROS 2 names and types).
slict_executable(slict_play SOURCES src/slict_play_main.cpp src/faults.cpp DEPS slict_app slict_io slict_dds slict_cli)
