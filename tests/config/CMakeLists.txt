slict_test(test_config SOURCES test_config.cpp DEPS slict_app slict_interfaces)
if(TARGET slict_sim_lib)
  target_link_libraries(test_config PRIVATE slict_sim_lib)
  target_compile_definitions(test_config PRIVATE SLICT_HAVE_SIM=1)
endif()

if(SLICT_DATA_DIR)
  slict_test(test_newer_college_times SOURCES test_newer_college_times.cpp DEPS slict_app slict_io)
endif()
