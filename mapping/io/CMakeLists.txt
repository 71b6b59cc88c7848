# slict_mapping_io: the map's file formats -- the keyframe store (SQLite, keyframe_store.hpp), the surface mesh PLY (mesh_ply.hpp), the native map file, the PLY/PCD point tables
# (readers and writers, pcd_ply.hpp) and the exports written with them, and the OpenVDB export (OpenVDB only in
# src/vdb_export.cpp).
slict_library(slict_mapping_io
  SOURCES
    src/map_file.cpp
    src/map_export.cpp
    src/vdb_export.cpp
    src/keyframe_store.cpp
    src/pcd_ply_common.cpp
    src/pcd_format.cpp
    src/ply_format.cpp
    src/mesh_ply.cpp
  PUBLIC_DEPS slict_mapping slict_mapping_geometry
  PRIVATE_DEPS OpenVDB::openvdb SQLite::SQLite3 ZLIB::ZLIB)
set_target_properties(slict_mapping_io PROPERTIES EXPORT_NAME mapping_io)
# The top-level install covers mapping/include; these headers live in mapping/io/include.
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
