# slict_cli: what the tools share: one command-line style for every slict executable on CLI11 (Debian
# libcli11-dev): --help, --version (the CMake project version), --set key=value, errors that name the bad
# flag, one rule for exit statuses (0 ok, 1 the run failed, 2 bad command line; tools/README.md); and JSON
# through nlohmann-json (Debian nlohmann-json3-dev).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
add_library(slict_cli STATIC src/cli.cpp src/json.cpp)
target_include_directories(slict_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(slict_cli PUBLIC slict_interfaces CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(slict_cli PRIVATE SLICT_VERSION="${PROJECT_VERSION}")
slict_set_warnings(slict_cli)
