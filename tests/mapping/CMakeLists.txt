slict_test(test_mapping
  SOURCES test_surfel_math.cpp test_surfel_map.cpp test_association.cpp test_snapshot.cpp
  DEPS slict_mapping)

slict_test(test_point_files SOURCES test_pcd_ply.cpp test_balm_poses.cpp DEPS slict_io)
if(SLICT_DATA_DIR)
  target_compile_definitions(test_point_files PRIVATE SLICT_HAVE_DATA=1)
endif()

slict_test(test_map_io SOURCES test_map_io.cpp DEPS slict_mapping_io slict_io OpenVDB::openvdb)

if(SLICT_DATA_DIR)
  slict_test(test_mapping_real_data SOURCES test_real_data.cpp DEPS slict_mapping slict_io)
endif()
