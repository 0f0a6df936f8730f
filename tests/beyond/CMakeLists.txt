softik_test(softik_beyond_test
  SOURCES beyond_test.cc cli_test.cc closed_loop_test.cc models_test.cc model_contract_test.cc
  DEPS softik::studies softik::solvers softik::models softik_testing)
add_dependencies(softik_beyond_test softik)
