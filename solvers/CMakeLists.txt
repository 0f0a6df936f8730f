softik_library(solvers
  SOURCES trainer.cc lm_trainer.cc gd_trainer.cc train_bp.cc recipe.cc global_init.cc train_beyond.cc spline_fit.cc
  PUBLIC_DEPS softik::models
  PRIVATE_DEPS Ceres::ceres NLopt::nlopt)
