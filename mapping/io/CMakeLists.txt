# slict_mapping_io: the map's file formats -- the keyframe store, the native map file, PLY/PCD exports (through slict_io's
# writers) and the OpenVDB export (OpenVDB only in src/vdb_export.cpp).
slict_library(slict_mapping_io
  SOURCES src/map_file.cpp src/map_export.cpp src/vdb_export.cpp src/keyframe_store.cpp
  PUBLIC_DEPS slict_mapping
  PRIVATE_DEPS slict_io OpenVDB::openvdb ZLIB::ZLIB)
set_target_properties(slict_mapping_io PROPERTIES EXPORT_NAME mapping_io)
# The top-level install covers mapping/include; these headers live in mapping/io/include.
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
