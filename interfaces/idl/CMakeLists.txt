# slict_idl: the ROS 2-layout message types (interfaces/idl/*.idl) compiled by Cyclone's idlc into C, in one
# static library (idlc_generate makes an INTERFACE library whose sources would otherwise be compiled into
# every consumer). Headers: #include "slict_idl/<file>.h".
set(SLICT_IDL_FILES
  builtin_interfaces.idl std_msgs.idl geometry_msgs.idl sensor_msgs.idl nav_msgs.idl tf2_msgs.idl slict_msgs.idl)
list(TRANSFORM SLICT_IDL_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
idlc_generate(TARGET slict_idl_generated FILES ${SLICT_IDL_FILES}
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR} WARNINGS no-implicit-extensibility)
get_target_property(_slict_idl_sources slict_idl_generated INTERFACE_SOURCES)
add_library(slict_idl STATIC ${_slict_idl_sources})
add_library(slict::slict_idl ALIAS slict_idl)
add_dependencies(slict_idl slict_idl_generated_generate)
target_link_libraries(slict_idl PUBLIC CycloneDDS::ddsc)
get_filename_component(_slict_idl_include ${CMAKE_CURRENT_BINARY_DIR} DIRECTORY)
target_include_directories(slict_idl PUBLIC
  $<BUILD_INTERFACE:${_slict_idl_include}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(slict_idl PROPERTIES EXPORT_NAME idl)
set_property(GLOBAL APPEND PROPERTY SLICT_EXPORTED_TARGETS slict_idl)
set(_slict_idl_headers ${SLICT_IDL_FILES})
list(TRANSFORM _slict_idl_headers REPLACE "^.*/([^/]+)\\.idl$" "${CMAKE_CURRENT_BINARY_DIR}/\\1.h")
install(FILES ${_slict_idl_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/slict_idl)
