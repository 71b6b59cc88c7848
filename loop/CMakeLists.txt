# slict_loop: keyframe database, loop candidates, point-to-plane ICP, SE(3) pose graph and the loop
# closer that ties them (METHOD.md step 9). No DDS, YAML or file formats in here (ARCHITECTURE.md).
file(GLOB SLICT_LOOP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# OpenMP: its runtime library alone, not OpenMP::OpenMP_CXX (which compiles with -fopenmp), for the calls that
# keep CHOLMOD to one thread (pose_graph.cpp). Compiled with -fopenmp, this library's Eigen products would be
# OpenMP-parallel, and the linker could give the odometry those instances of the same templates: its trajectory
# then moved by up to 6e-10 m on the quick start.
slict_library(slict_loop
  SOURCES ${SLICT_LOOP_SOURCES}
  PUBLIC_DEPS slict_interfaces Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres SuiteSparse::CHOLMOD ${OpenMP_CXX_LIBRARIES} nanoflann::nanoflann TBB::tbb
               tsl::robin_map)
set_target_properties(slict_loop PROPERTIES EXPORT_NAME loop)
add_subdirectory(node)
