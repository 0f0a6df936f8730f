softik_library(calibration
  SOURCES elongation_fit.cc offset_fit.cc
  PUBLIC_DEPS softik::models
  PRIVATE_DEPS Ceres::ceres)
