# slict_dds: a thin C++ layer over Cyclone DDS's C API (Debian has no cyclonedds-cxx): one participant per
# process, typed writers and readers of the slict_idl types, an executor (waitset thread), QoS profiles
# named after ROS 2's, request/reply in the ROS 2 service layout, and conversions between the IDL types and
# slict's core types (the PointCloud2 decoding is slict_msgs', shared with the bag readers).
slict_library(slict_dds
  SOURCES
    src/participant.cpp
    src/security.cpp
    src/qos.cpp
    src/endpoint.cpp
    src/publish_queue.cpp
    src/executor.cpp
    src/convert.cpp
    src/keyframe_codec.cpp
    src/cdr_sample.cpp
  PUBLIC_DEPS slict_interfaces slict_msgs slict_idl CycloneDDS::ddsc Threads::Threads
  PRIVATE_DEPS PkgConfig::ZSTD)
set_target_properties(slict_dds PROPERTIES EXPORT_NAME dds)
target_compile_definitions(slict_dds PRIVATE SLICT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
