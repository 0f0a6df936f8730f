softik_test(softik_calibration_test
  SOURCES elongation_fit_test.cc calibrate_cli_test.cc offset_fit_test.cc
  DEPS softik::calibration softik::core softik_testing Ceres::ceres)
