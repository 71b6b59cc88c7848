cmake_minimum_required(VERSION 3.20)
project(slict VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SLICT_BUILD_TESTS "Build the unit and integration tests" ON)
option(SLICT_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(SLICT_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
option(SLICT_WERROR "Treat warnings on slict's own code as errors" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SlictWarnings)
include(SlictDependencies)
include(GNUInstallDirs)
include(SlictData)

add_subdirectory(interfaces)
add_subdirectory(mapping)
add_subdirectory(odometry)
add_subdirectory(loop)
add_subdirectory(tools)

if(SLICT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(SlictPackage)

# The Debian package: `cpack -G DEB` in the build folder makes slict_<version>_<arch>.deb of what
# `cmake --install` installs (tools in bin/, the static libraries, headers and CMake package config, and the
# shipped configurations in share/slict/config), under /usr. Its run-time dependencies are the Debian
# packages of the shared libraries the tools link, found by dpkg-shlibdeps.
install(DIRECTORY ${CMAKE_SOURCE_DIR}/config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/slict/config)
set(CPACK_PACKAGE_NAME slict)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "lidar-inertial odometry and mapping (SLICT): libraries, tools and configurations, on Cyclone DDS")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "slict maintainers")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_GENERATOR DEB)
include(CPack)
