# slict_mapping: the multi-scale surfel octree and the point-to-surfel association (no file formats;
# those are in io/, the library slict_mapping_io).
slict_library(slict_mapping
  SOURCES
    src/options.cpp
    src/surfel_math.cpp
    src/node_store.cpp
    src/batch.cpp
    src/apply.cpp
    src/query.cpp
    src/batch_query.cpp
    src/surfel_map.cpp
    src/map_stats.cpp
    src/snapshot.cpp
    src/box_query.cpp
    src/map_query.cpp
  PUBLIC_DEPS slict_interfaces
  PRIVATE_DEPS TBB::tbb tsl::robin_map)
set_target_properties(slict_mapping PROPERTIES EXPORT_NAME mapping)
# The fast query and the exhaustive one must take bit-identical decisions (sphere-cube tests, eq. 3
# predicates): no fused multiply-add contraction that one call site gets and the other does not.
target_compile_options(slict_mapping PRIVATE -ffp-contract=off)

add_subdirectory(geometry)
add_subdirectory(io)
add_subdirectory(node)
