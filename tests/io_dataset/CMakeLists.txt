# Dataset layer: clouds through make_pointcloud2, both bag wire formats and decode_cloud, KITTI raw, the
# sensor source, BALM poses, slict_data. The decoding conventions themselves are tested in tests/msgs.
slict_test(test_io_cloud_roundtrip
  SOURCES test_cloud_roundtrip.cpp
  DEPS slict_io)
slict_test(test_io_kitti
  SOURCES test_kitti_synthetic.cpp test_sensor_source.cpp test_read_ahead.cpp
  DEPS slict_io)
slict_test(test_io_balm_poses SOURCES test_balm_poses.cpp DEPS slict_io)
if(SLICT_DATA_DIR)
  target_compile_definitions(test_io_balm_poses PRIVATE SLICT_HAVE_DATA=1)
endif()
if(TARGET slict_data_cli)
  slict_test(test_slict_data SOURCES test_slict_data.cpp DEPS slict_data_cli)
  target_compile_definitions(test_slict_data PRIVATE SLICT_DATA_TOOL="$<TARGET_FILE:slict_data>")
  add_dependencies(test_slict_data slict_data)
endif()
if(SLICT_DATA_DIR AND TARGET slict_data_cli)
  slict_test(test_io_kitti_real SOURCES test_kitti_real.cpp DEPS slict_io slict_data_cli)
endif()
