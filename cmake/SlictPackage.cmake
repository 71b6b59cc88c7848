# Exported package: after `cmake --install`, other projects can `find_package(slict)` and link
# slict::interfaces, slict::msgs, slict::mapping, slict::odometry, slict::loop, slict::io.
include(CMakePackageConfigHelpers)
get_property(_slict_targets GLOBAL PROPERTY SLICT_EXPORTED_TARGETS)
install(TARGETS ${_slict_targets} EXPORT slictTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
get_property(_slict_include_dirs GLOBAL PROPERTY SLICT_INCLUDE_DIRS)
list(REMOVE_DUPLICATES _slict_include_dirs)
foreach(_dir ${_slict_include_dirs})
  install(DIRECTORY ${_dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(EXPORT slictTargets NAMESPACE slict:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slict)
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/slictConfig.cmake.in
  ${CMAKE_BINARY_DIR}/slictConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slict)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/slictConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/slictConfig.cmake ${CMAKE_BINARY_DIR}/slictConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slict)
