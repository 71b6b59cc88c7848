# tools/: dataset I/O library (io/), the command-line tools (security/: slict_security), benchmarks and fuzzers.
# Each tool folder has its own CMakeLists.txt.
foreach(_sub cli io app data sim eval map remap offline nodes play record security bench fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_sub}/CMakeLists.txt)
    add_subdirectory(${_sub})
  endif()
endforeach()
