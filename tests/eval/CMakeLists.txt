slict_test(slict_eval_tests
  SOURCES
    association_test.cpp
    alignment_test.cpp
    metrics_test.cpp
    evaluation_test.cpp
    plot_test.cpp
  DEPS slict_eval_lib ZLIB::ZLIB)

# Python's own PNG/SVG/JSON parsers on the files the slict_eval executable writes.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME eval.python_checks_plot_files
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_plot_files.py
                   $<TARGET_FILE:slict_eval> ${CMAKE_BINARY_DIR}/test_tmp/eval_python)
endif()

if(SLICT_DATA_DIR)
  slict_test(slict_eval_real_data_tests SOURCES real_data_test.cpp DEPS slict_eval_lib)
endif()
