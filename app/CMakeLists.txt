add_executable(softik main.cc cli_common.cc)
target_link_libraries(softik PRIVATE softik::core softik::models softik::hw
  CLI11::CLI11 nlohmann_json::nlohmann_json)
softik_target_defaults(softik)
install(TARGETS softik RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
