softik_test(softik_models_test
  SOURCES bp_network_test.cc analytical_model_test.cc inversion_model_test.cc
  DEPS softik::models softik_testing Ceres::ceres)
