# The training command's code (option handling and the per-kind training
# functions), shared by the executable and the Python module (app/python/).
add_library(softik_app_train STATIC cli_common.cc commands_model.cc commands_inversion.cc
  commands_train_beyond.cc)
set_target_properties(softik_app_train PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(softik_app_train PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(softik_app_train PUBLIC softik::studies softik::core softik::models softik::solvers
  softik::calibration softik::hw CLI11::CLI11 nlohmann_json::nlohmann_json)
softik_target_defaults(softik_app_train)

add_executable(softik main.cc commands_study.cc commands_collect.cc commands_calibrate.cc commands_learn.cc)
# The real rig: cameras calibrate|track, import tracker, rig check.
target_sources(softik PRIVATE commands_rig.cc)
target_link_libraries(softik PRIVATE softik_app_train softik::studies softik::core softik::models softik::solvers softik::calibration softik::hw
  CLI11::CLI11 nlohmann_json::nlohmann_json)
softik_target_defaults(softik)
install(TARGETS softik RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Beyond the paper: collect excitation, beyond train|drive|compare-init|study.
target_sources(softik PRIVATE commands_beyond.cc)

# The Python module (import softik), when pybind11, Python 3 and numpy are found.
add_subdirectory(python)
