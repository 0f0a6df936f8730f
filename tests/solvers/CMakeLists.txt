softik_test(softik_solvers_test
  SOURCES trainer_test.cc bp_cli_test.cc spline_test.cc
  DEPS softik::solvers softik_testing Ceres::ceres)
add_dependencies(softik_solvers_test softik)
