# slict_loop: see ARCHITECTURE.md. Sources are added as the module grows.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src)
  file(GLOB SLICT_LOOP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
endif()
