softik_library(models
  SOURCES inverse_model.cc model_file.cc bp_network.cc bp_model.cc
    analytical_model.cc inversion_model.cc
    ensemble_model.cc hysteresis_model.cc spline_model.cc
  PUBLIC_DEPS softik::core nlohmann_json::nlohmann_json
  PRIVATE_DEPS NLopt::nlopt)
