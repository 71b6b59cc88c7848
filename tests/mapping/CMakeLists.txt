slict_test(test_mapping
  SOURCES test_surfel_math.cpp test_surfel_map.cpp test_association.cpp test_snapshot.cpp
  DEPS slict_mapping)

slict_test(test_map_query SOURCES test_map_query.cpp DEPS slict_mapping slict_mapping_geometry)
slict_test(test_mesh_export SOURCES test_mesh_export.cpp DEPS slict_mapping_io)

slict_test(test_point_files SOURCES test_pcd_ply.cpp DEPS slict_mapping_io)
if(SLICT_DATA_DIR)
  target_compile_definitions(test_point_files PRIVATE SLICT_HAVE_DATA=1)
endif()

slict_test(test_map_io SOURCES test_map_io.cpp DEPS slict_mapping_io OpenVDB::openvdb ZLIB::ZLIB)

if(SLICT_DATA_DIR)
  slict_test(test_mapping_real_data SOURCES test_real_data.cpp DEPS slict_mapping slict_mapping_io slict_io)
endif()

if(SLICT_DATA_DIR AND TARGET slict_map)
  add_test(NAME slict_map_kitti_exports
    COMMAND ${CMAKE_COMMAND} -DSLICT_MAP=$<TARGET_FILE:slict_map>
      -DKITTI=${SLICT_UNPACKED_DATA_DIR}/kitti_0005_head -DGT=${SLICT_DATA_DIR}/kitti_0005_head.gt_velo.kitti
      -DOUT=${CMAKE_BINARY_DIR}/test_tmp/slict_map_kitti -P ${CMAKE_CURRENT_SOURCE_DIR}/check_slict_map.cmake)
endif()
