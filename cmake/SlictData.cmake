# Real sensor data from ../shared/data (never copied into the repository). When it is there,
# SLICT_DATA_DIR points at it and the archives are unpacked once into the build folder
# (SLICT_UNPACKED_DATA_DIR/kitti_0005_head, .../balm_head). When it is not, both stay empty and the
# tests that need them are not registered.
set(SLICT_DATA_DIR "" CACHE PATH "Folder of the shared real data (default: ../shared/data beside the source)")
if(NOT SLICT_DATA_DIR AND EXISTS ${CMAKE_SOURCE_DIR}/../shared/data/README.md)
  get_filename_component(_d ${CMAKE_SOURCE_DIR}/../shared/data ABSOLUTE)
  set(SLICT_DATA_DIR ${_d} CACHE PATH "" FORCE)
endif()
set(SLICT_UNPACKED_DATA_DIR "")
if(SLICT_DATA_DIR)
  set(SLICT_UNPACKED_DATA_DIR ${CMAKE_BINARY_DIR}/data)
  file(MAKE_DIRECTORY ${SLICT_UNPACKED_DATA_DIR})
  foreach(_set kitti_0005_head balm_head)
    if(EXISTS ${SLICT_DATA_DIR}/${_set}.tar.xz AND NOT EXISTS ${SLICT_UNPACKED_DATA_DIR}/${_set}/SHA256SUMS)
      message(STATUS "slict: unpacking ${_set}.tar.xz into ${SLICT_UNPACKED_DATA_DIR}")
      execute_process(COMMAND tar -xJf ${SLICT_DATA_DIR}/${_set}.tar.xz -C ${SLICT_UNPACKED_DATA_DIR}
                      RESULT_VARIABLE _rc)
      if(NOT _rc EQUAL 0)
        message(WARNING "slict: could not unpack ${_set}.tar.xz; tests on it are skipped")
      endif()
    endif()
  endforeach()
endif()
