# slict_app: the composition of every module's options into one configuration file (what the
# offline tool and the components load), shared by the tools.
slict_library(slict_app
  SOURCES src/system_options.cpp
  PUBLIC_DEPS slict_interfaces slict_mapping slict_odometry slict_loop)
set_target_properties(slict_app PROPERTIES EXPORT_NAME app)

slict_executable(slict_config SOURCES src/slict_config_main.cpp DEPS slict_app slict_cli)
