# slict_data: inspect recorded datasets (info, dump). The commands are a small library so the tests can
# run them in-process; slict_data_main.cpp is the thin main.
add_library(slict_data_cli STATIC data_cli.cpp data_info.cpp data_dump.cpp)
target_include_directories(slict_data_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(slict_data_cli PUBLIC slict_io PRIVATE slict_cli)
slict_set_warnings(slict_data_cli)
slict_executable(slict_data SOURCES slict_data_main.cpp DEPS slict_data_cli)
