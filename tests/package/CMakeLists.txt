# find_package(slict) works after install: install into a scratch prefix, then configure and build a
# small consumer project against it, and run it. The consumer is compiled and linked as this build was (its
# compiler and flags): static libraries built with a sanitizer (scripts/sanitize.sh) need its runtime.
add_test(NAME package_find_package_after_install
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    "-DCONSUMER_CC=${CMAKE_C_COMPILER}"
    "-DCONSUMER_CXX=${CMAKE_CXX_COMPILER}"
    "-DCONSUMER_C_FLAGS=${CMAKE_C_FLAGS}"
    "-DCONSUMER_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DCONSUMER_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    -DCONSUMER_SRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK=${CMAKE_BINARY_DIR}/test_tmp/package
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_package.cmake)
set_tests_properties(package_find_package_after_install PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)

# The Debian package: cpack -G DEB, extracted with dpkg-deb -x, tools run from it (check_deb.cmake).
find_program(SLICT_DPKG_DEB dpkg-deb)
if(SLICT_DPKG_DEB)
  add_test(NAME package_deb
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${CMAKE_BINARY_DIR}
      -DVERSION=${PROJECT_VERSION}
      -DCPACK=${CMAKE_CPACK_COMMAND}
      -DWORK=${CMAKE_BINARY_DIR}/test_tmp/package_deb
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_deb.cmake)
  set_tests_properties(package_deb PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE LABELS package)
endif()
