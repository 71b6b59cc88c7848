slict_test(slict_eval_tests
  SOURCES
    association_test.cpp
    alignment_test.cpp
    metrics_test.cpp
    evaluation_test.cpp
    plot_test.cpp
  DEPS slict_eval_lib PkgConfig::CAIRO)

# The slict_eval executable's files read by other programs: Python's own PNG (struct + zlib), XML and JSON
# parsers, pdftotext (poppler) for the PDF's text and rsvg-convert (librsvg) to render the SVG.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME eval.python_checks_plot_files
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_plot_files.py
                   $<TARGET_FILE:slict_eval> ${CMAKE_BINARY_DIR}/test_tmp/eval_python)
endif()

if(SLICT_DATA_DIR)
  slict_test(slict_eval_real_data_tests SOURCES real_data_test.cpp DEPS slict_eval_lib)
endif()
