softik_library(core
  SOURCES csv.cc dataset.cc error.cc file_util.cc format.cc metrics.cc parallel.cc progress.cc types.cc version.cc
  PUBLIC_DEPS Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json)
target_include_directories(softik_core PRIVATE ${PROJECT_BINARY_DIR}/generated)
add_dependencies(softik_core softik_version_info)
