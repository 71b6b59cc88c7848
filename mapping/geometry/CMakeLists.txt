# slict_mapping_geometry: CGAL where it serves the map server's geometry -- a Kd-tree over surfel means for box
# and sphere queries (surfel_index.hpp) and the triangle mesh of the map surface (surface_mesh.hpp). CGAL is
# only in the two .cpp files.
slict_library(slict_mapping_geometry
  SOURCES
    src/surfel_index.cpp
    src/surface_mesh.cpp
  PUBLIC_DEPS slict_mapping
  PRIVATE_DEPS CGAL::CGAL)
set_target_properties(slict_mapping_geometry PROPERTIES EXPORT_NAME mapping_geometry)
# The top-level install covers mapping/include; these headers live in mapping/geometry/include.
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# GCC 12 at -O3 reports -Wnull-dereference inside code inlined from CGAL's triangulation data structure and
# Kd-tree (std::pair and placement new on their compact containers), none of it in these files' own lines.
target_compile_options(slict_mapping_geometry PRIVATE -Wno-null-dereference)
