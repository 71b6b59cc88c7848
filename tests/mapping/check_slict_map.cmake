# Runs slict_map on the first KITTI frames and checks its outputs: the files exist, the VDB lists its
# grids with vdb_print (when installed), and the native map file starts with its magic (loading it back is
# tested in test_map_io).
# -DSLICT_MAP=<exe> -DKITTI=<drive folder> -DGT=<trajectory> -DOUT=<prefix>
execute_process(COMMAND ${SLICT_MAP} --kitti ${KITTI} --trajectory ${GT} --count 5 --query-scan 2 --out ${OUT}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "slict_map failed (${rc}): ${err}")
endif()
if(NOT out MATCHES "points [0-9]+ in 5 keyframes" OR NOT out MATCHES "associated")
  message(FATAL_ERROR "unexpected slict_map output:\n${out}")
endif()
foreach(f ${OUT}_points.ply ${OUT}_surfels.ply ${OUT}.vdb ${OUT}.slictmap)
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "slict_map did not write ${f}")
  endif()
endforeach()
file(READ ${OUT}.slictmap magic LIMIT 8 HEX)
if(NOT magic STREQUAL "534c4943544d4150")  # "SLICTMAP"
  message(FATAL_ERROR "${OUT}.slictmap has no SLICTMAP magic")
endif()
find_program(VDB_PRINT vdb_print)
if(VDB_PRINT)
  execute_process(COMMAND ${VDB_PRINT} -l ${OUT}.vdb RESULT_VARIABLE rc OUTPUT_VARIABLE listing)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "vdb_print cannot read ${OUT}.vdb")
  endif()
  foreach(grid count density planarity normal mean_offset)
    if(NOT listing MATCHES "Name: ${grid}")
      message(FATAL_ERROR "vdb_print does not list grid ${grid}:\n${listing}")
    endif()
  endforeach()
endif()
