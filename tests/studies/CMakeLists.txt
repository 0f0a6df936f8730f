softik_test(softik_studies_test
  SOURCES report_test.cc sweep_test.cc figure8_test.cc plot_test.cc table1_test.cc study_test.cc
  DEPS softik::studies softik_testing)
target_compile_definitions(softik_studies_test PRIVATE
  SOFTIK_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
