# slict_interfaces: core types, Lie-group helpers, typed options (+ their YAML front-end).
slict_library(slict_interfaces
  SOURCES
    src/time.cpp
    src/status.cpp
    src/pose.cpp
    src/correction.cpp
    src/lie.cpp
    src/options.cpp
    src/options_yaml.cpp
    src/sensors.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp)
set_target_properties(slict_interfaces PROPERTIES EXPORT_NAME interfaces)

add_subdirectory(msgs)
