softik_test(softik_hw_test
  SOURCES rod_test.cc hysteresis_test.cc rig_config_test.cc sim_rig_test.cc collect_test.cc
          collect_cli_test.cc cc_assumptions_test.cc
  DEPS softik::hw softik_testing)
