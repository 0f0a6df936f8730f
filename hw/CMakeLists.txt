softik_library(hw
  SOURCES rig.cc rig_factory.cc rig_config.cc rod.cc hysteresis.cc sim_rig.cc collect.cc
  PUBLIC_DEPS softik::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json ${OpenCV_LIBS})
