slict_test(test_offline SOURCES test_offline.cpp DEPS slict_offline_lib slict_io slict_eval_lib slict_mapping_io PkgConfig::CAIRO)
target_compile_definitions(test_offline PRIVATE SLICT_SIM_BIN="$<TARGET_FILE:slict_sim>")
add_dependencies(test_offline slict_sim)

slict_test(test_offline_two_lidars SOURCES test_offline_two_lidars.cpp DEPS slict_offline_lib)
target_compile_definitions(test_offline_two_lidars PRIVATE SLICT_SIM_BIN="$<TARGET_FILE:slict_sim>")
add_dependencies(test_offline_two_lidars slict_sim)

# Loop closure through the estimator and slict_offline (sequences from slict_sim, as above).
slict_test(test_loop_offline SOURCES test_loop_offline.cpp DEPS slict_offline_lib slict_io slict_app slict_odometry slict_eval_lib)
target_compile_definitions(test_loop_offline PRIVATE SLICT_SIM_BIN="$<TARGET_FILE:slict_sim>")
add_dependencies(test_loop_offline slict_sim)

# The same bag twice, idle and with a core kept busy: byte-identical trajectories.
slict_test(test_offline_repeatable SOURCES test_offline_repeatable.cpp DEPS slict_offline_lib)
target_compile_definitions(test_offline_repeatable PRIVATE SLICT_SIM_BIN="$<TARGET_FILE:slict_sim>")
add_dependencies(test_offline_repeatable slict_sim)

# The summary's loop rejection text (a private header of tools/offline/src).
slict_test(test_loop_report SOURCES test_loop_report.cpp DEPS slict_offline_lib)
target_include_directories(test_loop_report PRIVATE ${CMAKE_SOURCE_DIR}/tools/offline/src)

# slict_offline --mcap read back by the independent npm reader (tests/fixtures/npm, installed by tests/io_ros2's
# slict_test_npm target) when node and npm exist.
slict_test(test_offline_mcap SOURCES test_offline_mcap.cpp)
target_compile_definitions(test_offline_mcap PRIVATE SLICT_SIM_BIN="$<TARGET_FILE:slict_sim>"
  SLICT_OFFLINE_BIN="$<TARGET_FILE:slict_offline>")
add_dependencies(test_offline_mcap slict_sim slict_offline)
find_program(SLICT_NODE_EXECUTABLE node)
find_program(SLICT_NPM_EXECUTABLE npm)
if(SLICT_NODE_EXECUTABLE AND SLICT_NPM_EXECUTABLE AND (NOT SLICT_TEST_DIRS OR "io_ros2" IN_LIST SLICT_TEST_DIRS))
  target_compile_definitions(test_offline_mcap PRIVATE
    SLICT_NODE_EXECUTABLE="${SLICT_NODE_EXECUTABLE}"
    SLICT_NODE_PATH="${CMAKE_BINARY_DIR}/npm/node_modules"
    SLICT_OFFLINE_SCRIPTS="${CMAKE_CURRENT_SOURCE_DIR}")
  add_dependencies(test_offline_mcap slict_test_npm)
endif()
