# studies/: trajectories, the drive loop, sweeps, Table 1, figures and reports.
# Ceres and NLopt are private and only for their version macros (provenance.cc).
softik_library(studies
  SOURCES analytical_geometry.cc beyond.cc beyond_report.cc bp_training.cc closed_loop.cc drive.cc figure8.cc figures.cc
          internal/staging.cc learn.cc paper_data_rig.cc paper_metrics.cc paper_offline.cc paper_report.cc paper_softik.cc plot.cc
          provenance.cc reach.cc reach_oracle.cc report.cc study_data_check.cc study_paper.cc study_paper_options.cc
          surrogate_rig.cc sweep.cc table1.cc
  PUBLIC_DEPS softik::models softik::hw nlohmann_json::nlohmann_json
  PRIVATE_DEPS softik::solvers softik::calibration Ceres::ceres NLopt::nlopt)
# internal/ holds headers private to the library (the paper study's state):
# softik_library installs the folder's top-level *.h only, so they stay out.
# OpenCV is linked by hw alone; its version reaches the provenance from the build.
target_compile_definitions(softik_studies PRIVATE SOFTIK_OPENCV_VERSION="${OpenCV_VERSION}")
