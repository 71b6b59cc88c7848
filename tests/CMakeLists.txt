# Tests mirror the modules: tests/<name>/CMakeLists.txt each. Tests that need ../shared/data are
# registered only when SLICT_DATA_DIR is set (see cmake/SlictData.cmake).
include(GoogleTest)


# slict_test(name SOURCES ... DEPS ... [LABELS ...]): a GoogleTest executable, each TEST a ctest case.
function(slict_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SLICT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SLICT_TEST_TMP_DIR="${CMAKE_BINARY_DIR}/test_tmp"
    SLICT_DATA_DIR="${SLICT_DATA_DIR}"
    SLICT_UNPACKED_DATA_DIR="${SLICT_UNPACKED_DATA_DIR}")
  slict_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}"
                       WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endfunction()

file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test_tmp)

# DDS tests (tests/dds, tests/interop) each use their own domain id: a base plus the test's offset
# (tests/dds/domains.hpp). The base, one of 10, 60, 110, 160, comes from the build folder so that two
# checkouts testing at once on one machine stay apart. -DSLICT_TEST_DOMAIN_BASE=N sets it by hand
# (N + the largest offset must stay at or below 230).
if(NOT DEFINED SLICT_TEST_DOMAIN_BASE)
  string(MD5 _slict_build_hash "${CMAKE_BINARY_DIR}")
  string(SUBSTRING "${_slict_build_hash}" 0 2 _slict_build_hash)
  math(EXPR SLICT_TEST_DOMAIN_BASE "10 + (0x${_slict_build_hash} % 4) * 50")
endif()
set(SLICT_TEST_DIRS "" CACHE STRING "Build only these tests/ subfolders (a ;-list of names); empty: all")
file(GLOB _test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_dir ${_test_dirs})
  get_filename_component(_name ${_dir} NAME)
  if(SLICT_TEST_DIRS AND NOT _name IN_LIST SLICT_TEST_DIRS)
    continue()
  endif()
  if(IS_DIRECTORY ${_dir} AND EXISTS ${_dir}/CMakeLists.txt)
    add_subdirectory(${_dir})
  endif()
endforeach()
