softik_library(hw
  SOURCES rig.cc rig_factory.cc rig_config.cc rod.cc hysteresis.cc sim_rig.cc collect.cc
  PUBLIC_DEPS softik::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json ${OpenCV_LIBS})
# The real rig: protocol, serial and exec rigs, cameras and the stereo tracker.
target_sources(softik_hw PRIVATE protocol.cc protocol_client.cc serial_rig.cc exec_rig.cc
  cameras.cc stereo_tracker.cc tracker_import.cc sample_journal.cc)
