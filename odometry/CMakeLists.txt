# slict_odometry: synchronisation, IMU propagation, deskew, preintegration, factors and the sliding-window
# estimator (METHOD.md steps 1-8). Plain types only: no DDS, YAML or file formats (ARCHITECTURE.md).
# Every .cpp in src/ is part of the library, so any file saved there must compile.
file(GLOB SLICT_ODOMETRY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
slict_library(slict_odometry
  SOURCES ${SLICT_ODOMETRY_SOURCES}
  PUBLIC_DEPS slict_interfaces slict_mapping Ceres::ceres TBB::tbb
  PRIVATE_DEPS tsl::robin_map)
set_target_properties(slict_odometry PROPERTIES EXPORT_NAME odometry)
add_subdirectory(node)
