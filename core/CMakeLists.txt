softik_library(core
  SOURCES csv.cc dataset.cc error.cc file_util.cc metrics.cc parallel.cc progress.cc types.cc
  PUBLIC_DEPS Eigen3::Eigen Threads::Threads)
