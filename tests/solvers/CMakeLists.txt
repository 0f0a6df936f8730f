softik_test(softik_solvers_test
  SOURCES trainer_test.cc
  DEPS softik::solvers softik_testing Ceres::ceres)
