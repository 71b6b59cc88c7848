# slict_io: readers and writers of the datasets users have (ROS 1 bags, ROS 2 .db3 and MCAP, KITTI raw),
# the ROS 1 message serialisation. PointCloud2/Imu decoding is slict_msgs (interfaces/msgs).
file(GLOB SLICT_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
slict_library(slict_io
  SOURCES ${SLICT_IO_SOURCES}
  PUBLIC_DEPS slict_interfaces slict_msgs
  PRIVATE_DEPS BZip2::BZip2 PkgConfig::LZ4 PkgConfig::ZSTD SQLite::SQLite3 yaml-cpp ZLIB::ZLIB Threads::Threads)
set_target_properties(slict_io PROPERTIES EXPORT_NAME io)
