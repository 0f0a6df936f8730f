# The real rig: protocol, firmware logic on the host, SerialRig behind a
# pseudo-terminal, ExecRig against the example adapter, the stereo tracker on
# rendered images and on OpenCV's real stereo sample (opencv-doc), Tracker
# import.
softik_test(softik_hw_real_test
  SOURCES protocol_test.cc firmware_test.cc serial_rig_test.cc exec_rig_test.cc
          stereo_tracker_test.cc tracker_import_test.cc sample_journal_test.cc study_exec_test.cc
          commands_rig_test.cc image_io_test.cc stereo_real_test.cc fake_firmware.cc
          ${PROJECT_SOURCE_DIR}/hw/firmware/softik_valves/controller.cpp
  DEPS softik::hw softik_testing ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(softik_hw_real_test PRIVATE ${PROJECT_SOURCE_DIR}/hw/firmware/softik_valves)
