softik_library(solvers
  SOURCES trainer.cc lm_trainer.cc gd_trainer.cc train_bp.cc
  PUBLIC_DEPS softik::models
  PRIVATE_DEPS Ceres::ceres)
