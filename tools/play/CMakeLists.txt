# slict_play: a recorded dataset onto DDS topics (ROS 2 names and types).
find_package(CLI11 REQUIRED)
slict_executable(slict_play SOURCES src/slict_play_main.cpp DEPS slict_app slict_io slict_dds CLI11::CLI11)
