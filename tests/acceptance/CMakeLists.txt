# Acceptance tests of ../shared/spec/CLI.md and DATA.md: black-box runs of
# the softik executable (SOFTIK_EXE) on small synthetic data.
softik_test(softik_acceptance_test
  SOURCES commands_test.cc limits_test.cc input_test.cc hostile_input_test.cc
  DEPS softik_testing nlohmann_json::nlohmann_json)
add_dependencies(softik_acceptance_test softik)
# GCC 12's false positive inside libstdc++'s std::regex under the sanitizers
# (see tests/studies/CMakeLists.txt); commands_test.cc uses std::regex.
if(SOFTIK_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(commands_test.cc PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
