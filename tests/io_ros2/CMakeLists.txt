# ROS 2 bags (.db3, MCAP) and open_bag; plain CDR itself is tested in tests/msgs. The cross-checks against
# independent npm tools (@mcap/core, @foxglove/rosmsg2-serialization) are registered only when node and npm
# exist: the build then installs tests/fixtures/npm (package.json + package-lock.json, exact versions) with
# `npm ci` into <build>/npm.
slict_test(test_io_ros2
  SOURCES test_mcap.cpp test_db3.cpp test_bag_open.cpp
  DEPS slict_io SQLite::SQLite3)

find_program(SLICT_NODE_EXECUTABLE node)
find_program(SLICT_NPM_EXECUTABLE npm)
if(NOT SLICT_NODE_EXECUTABLE OR NOT SLICT_NPM_EXECUTABLE)
  message(STATUS "slict: node/npm not found: the npm cross-checks of ROS 2 bags are not built")
  return()
endif()

set(_npm_src ${CMAKE_SOURCE_DIR}/tests/fixtures/npm)
set(_npm_dir ${CMAKE_BINARY_DIR}/npm)
set(_npm_stamp ${_npm_dir}/node_modules/.slict-npm-ci.stamp)
add_custom_command(OUTPUT ${_npm_stamp}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_npm_dir}
  COMMAND ${CMAKE_COMMAND} -E copy ${_npm_src}/package.json ${_npm_src}/package-lock.json ${_npm_dir}
  COMMAND ${SLICT_NPM_EXECUTABLE} ci --prefix ${_npm_dir} --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${_npm_stamp}
  DEPENDS ${_npm_src}/package.json ${_npm_src}/package-lock.json
  COMMENT "npm ci: independent MCAP/CDR tools for the ROS 2 bag tests"
  VERBATIM)
add_custom_target(slict_test_npm DEPENDS ${_npm_stamp})

slict_test(test_io_ros2_npm
  SOURCES test_ros2_npm.cpp
  DEPS slict_io SQLite::SQLite3)
add_dependencies(test_io_ros2_npm slict_test_npm)
target_compile_definitions(test_io_ros2_npm PRIVATE
  SLICT_NODE_EXECUTABLE="${SLICT_NODE_EXECUTABLE}"
  SLICT_NODE_PATH="${_npm_dir}/node_modules"
  SLICT_IO_ROS2_SCRIPTS="${CMAKE_CURRENT_SOURCE_DIR}")
