# Loop closure: ICP on simulated pairs and the real registration pair, the pose graph on synthetic loops,
# the candidate search against brute force, the loop closer, options.
add_library(slict_loop_test_scene STATIC sim_scene.cpp)
target_link_libraries(slict_loop_test_scene PUBLIC slict_loop)
slict_set_warnings(slict_loop_test_scene)

slict_test(test_loop
  SOURCES test_icp.cpp test_pose_graph.cpp test_keyframe_database.cpp test_loop_closer.cpp test_relocalizer_unit.cpp
    test_fleet_corrector.cpp
  DEPS slict_loop slict_loop_test_scene)

if(SLICT_DATA_DIR)
  slict_test(test_loop_real_data
    SOURCES test_icp_real.cpp test_relocalizer_real.cpp
    DEPS slict_loop slict_mapping_io slict_loop_test_scene)
endif()

# Corrections as the odometry takes them: the prior under a change of world, the window shift, keyframe moves.
slict_test(test_odometry_correction
  SOURCES test_odometry_correction.cpp
  DEPS slict_odometry)

slict_test(test_keyframe_store
  SOURCES test_keyframe_store.cpp
  DEPS slict_mapping_io SQLite::SQLite3)

if(TARGET slict_remap_lib)
  slict_test(test_remap
    SOURCES test_remap.cpp
    DEPS slict_remap_lib slict_mapping_io slict_loop_test_scene)
endif()

# Relocalisation in a saved map: simulated urban map, starts near and far from the path and in another world.
if(TARGET slict_sim_lib)
  slict_test(test_relocalizer
    SOURCES test_relocalizer.cpp
    DEPS slict_loop slict_sim_lib slict_loop_test_scene)
endif()
