# slict_eval: trajectory evaluation (association, Umeyama alignment, ATE, RPE, JSON) and the figures of
# slict_eval and slict_offline, drawn with cairo (PNG, SVG, PDF).
# The library is internal to the tools (not exported); slict_offline links it for its run report and map picture.

add_library(slict_eval_lib STATIC
  src/options.cpp
  src/association.cpp
  src/alignment.cpp
  src/metrics.cpp
  src/evaluation.cpp
  src/json_report.cpp
  src/figure.cpp
  src/render.cpp
  src/plot.cpp
  src/cli.cpp)
target_include_directories(slict_eval_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(slict_eval_lib PUBLIC slict_interfaces slict_cli PRIVATE PkgConfig::CAIRO)
slict_set_warnings(slict_eval_lib)

slict_executable(slict_eval SOURCES src/main.cpp DEPS slict_eval_lib)
