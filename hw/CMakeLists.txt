softik_library(hw
  SOURCES rig.cc rig_factory.cc rig_config.cc rod.cc hysteresis.cc sim_rig.cc collect.cc
  PUBLIC_DEPS softik::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_calib3d
               ${CMAKE_DL_LIBS})
# The real rig: protocol, serial and exec rigs, cameras and the stereo tracker.
target_sources(softik_hw PRIVATE protocol.cc protocol_client.cc serial_rig.cc exec_rig.cc
  cameras.cc camera_boards.cc camera_calibration.cc camera_order.cc stereo_tracker.cc
  tracker_import.cc sample_journal.cc image_io.cc)

# OpenCV's imgcodecs and videoio (and the ~240 libraries they load) live in a
# plugin that hw/image_io.cc opens on first use: beside the softik executable
# in the build tree, in LIBDIR/softik when installed.
add_library(softik_image_io MODULE image_io_plugin.cc)
target_include_directories(softik_image_io PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(softik_image_io PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
set_target_properties(softik_image_io PROPERTIES PREFIX "" SUFFIX ".so"
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/app
  CXX_VISIBILITY_PRESET hidden)
softik_target_defaults(softik_image_io)
install(TARGETS softik_image_io LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/softik)
add_dependencies(softik_hw softik_image_io)
set_source_files_properties(image_io.cc PROPERTIES COMPILE_DEFINITIONS
  "SOFTIK_INSTALL_LIBDIR=\"${CMAKE_INSTALL_LIBDIR}\";SOFTIK_INSTALLED_PLUGIN=\"${CMAKE_INSTALL_FULL_LIBDIR}/softik/softik_image_io.so\";SOFTIK_BUILD_PLUGIN=\"${PROJECT_BINARY_DIR}/app/softik_image_io.so\"")
