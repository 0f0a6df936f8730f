softik_test(softik_app_test
  SOURCES cli_conventions_test.cc readme_steps_test.cc
  DEPS softik::core softik_testing)
add_dependencies(softik_app_test softik)
