# studies/: trajectories, the drive loop, sweeps, Table 1, figures and reports.
set(softik_studies_private nlohmann_json::nlohmann_json Ceres::ceres NLopt::nlopt)
list(APPEND softik_studies_private softik::solvers)
foreach(dep softik::calibration)
  if(TARGET ${dep})
    list(APPEND softik_studies_private ${dep})
  endif()
endforeach()
softik_library(studies
  SOURCES bp_training.cc closed_loop.cc drive.cc figure8.cc figures.cc plot.cc reach.cc report.cc sweep.cc table1.cc
  PUBLIC_DEPS softik::models softik::hw nlohmann_json::nlohmann_json
  PRIVATE_DEPS ${softik_studies_private})
