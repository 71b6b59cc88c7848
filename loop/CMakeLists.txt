# slict_loop: keyframe database, loop candidates, point-to-plane ICP, SE(3) pose graph and the loop
# closer that ties them (METHOD.md step 9). No DDS, YAML or file formats in here (ARCHITECTURE.md).
file(GLOB SLICT_LOOP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
slict_library(slict_loop
  SOURCES ${SLICT_LOOP_SOURCES}
  PUBLIC_DEPS slict_interfaces Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres SuiteSparse::CHOLMOD OpenMP::OpenMP_CXX nanoflann::nanoflann TBB::tbb tsl::robin_map)
set_target_properties(slict_loop PROPERTIES EXPORT_NAME loop)
add_subdirectory(node)
