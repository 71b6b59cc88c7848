slict_test(test_offline SOURCES test_offline.cpp DEPS slict_offline_lib slict_io)
target_compile_definitions(test_offline PRIVATE SLICT_SIM_BIN="$<TARGET_FILE:slict_sim>")
add_dependencies(test_offline slict_sim)
