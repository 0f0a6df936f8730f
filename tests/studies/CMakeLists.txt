softik_test(softik_studies_test
  SOURCES report_test.cc sweep_test.cc figure8_test.cc plot_test.cc table1_test.cc study_test.cc
          study_general_test.cc input_decay_test.cc learn_test.cc study_data_check_test.cc study_data_test.cc
          surrogate_rig_test.cc offline_study_test.cc
  DEPS softik::studies softik_testing)
add_dependencies(softik_studies_test softik)
target_compile_definitions(softik_studies_test PRIVATE
  SOFTIK_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
# GCC 12 warns "may be used uninitialized" inside libstdc++'s std::regex when
# the sanitizers instrument it (a false positive the GCC manual warns of for
# -fsanitize builds); study_test.cc uses std::regex.
if(SOFTIK_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(study_test.cc PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
