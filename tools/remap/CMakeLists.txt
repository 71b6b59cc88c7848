# slict_remap: offline re-mapping from a keyframe store with corrected poses.
add_library(slict_remap_lib STATIC src/remap.cpp)
target_include_directories(slict_remap_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(slict_remap_lib PUBLIC slict_mapping slict_interfaces PRIVATE slict_mapping_io)
slict_set_warnings(slict_remap_lib)

slict_executable(slict_remap SOURCES src/slict_remap_main.cpp DEPS slict_remap_lib slict_mapping_io slict_cli)
