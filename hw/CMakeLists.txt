softik_library(hw
  SOURCES rig.cc
  PUBLIC_DEPS softik::core
  PRIVATE_DEPS ${OpenCV_LIBS})
