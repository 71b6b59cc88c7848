# Dataset layer: PointCloud2/Imu decoding conventions, KITTI raw, the sensor source, slict_data.
slict_test(test_io_cloud_decode
  SOURCES test_cloud_decode.cpp test_cloud_roundtrip.cpp test_azimuth.cpp
  DEPS slict_io)
slict_test(test_io_kitti
  SOURCES test_kitti_synthetic.cpp test_sensor_source.cpp
  DEPS slict_io)
if(SLICT_DATA_DIR)
  slict_test(test_io_kitti_real SOURCES test_kitti_real.cpp DEPS slict_io)
endif()
