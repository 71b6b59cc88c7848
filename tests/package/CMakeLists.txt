# find_package(slict) works after install: install into a scratch prefix, then configure and build a
# small consumer project against it, and run it.
add_test(NAME package_find_package_after_install
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DCONSUMER_SRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK=${CMAKE_BINARY_DIR}/test_tmp/package
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_package.cmake)
set_tests_properties(package_find_package_after_install PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
