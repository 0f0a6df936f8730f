add_executable(softik main.cc cli_common.cc commands_study.cc commands_collect.cc commands_model.cc
  commands_calibrate.cc commands_inversion.cc)
# The real rig: cameras calibrate|track, import tracker, rig check.
target_sources(softik PRIVATE commands_rig.cc)
target_link_libraries(softik PRIVATE softik::studies softik::core softik::models softik::solvers softik::calibration softik::hw
  CLI11::CLI11 nlohmann_json::nlohmann_json)
softik_target_defaults(softik)
install(TARGETS softik RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Beyond the paper: collect excitation, beyond train|drive|compare-init|study.
target_sources(softik PRIVATE commands_beyond.cc)
