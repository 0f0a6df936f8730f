# Acceptance tests of ../shared/spec/CLI.md and DATA.md: black-box runs of
# the softik executable (SOFTIK_EXE) on small synthetic data.
softik_test(softik_acceptance_test
  SOURCES commands_test.cc limits_test.cc input_test.cc
  DEPS softik_testing nlohmann_json::nlohmann_json)
add_dependencies(softik_acceptance_test softik)
