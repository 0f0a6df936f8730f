# Google Benchmark programs and the peer comparison's softik side; built in the
# release preset, never part of ctest. Run them all with bench/run.

# Inference and training benchmarks (need the models and trainers).
if(TARGET softik::solvers)
  add_library(softik_bench_data STATIC bench_data.cc)
  target_link_libraries(softik_bench_data PUBLIC softik::core PRIVATE softik::hw)
  target_include_directories(softik_bench_data PUBLIC ${PROJECT_SOURCE_DIR})
  softik_target_defaults(softik_bench_data)

  # The C++ side of bench/python_predict.py (the Python module's predict).
  add_executable(python_predict_bench python_predict_bench.cc)
  target_link_libraries(python_predict_bench PRIVATE softik_bench_data softik::models softik::solvers
    softik::studies benchmark::benchmark)
  softik_target_defaults(python_predict_bench)

  foreach(name inference_bench train_bench)
    add_executable(${name} ${name}.cc)
    target_link_libraries(${name} PRIVATE softik_bench_data softik::models softik::solvers
      benchmark::benchmark)
    softik_target_defaults(${name})
  endforeach()

  # The LM trainer's linear-solver cost, on Ceres directly.
  add_executable(lm_linear_solver_bench lm_linear_solver_bench.cc)
  target_link_libraries(lm_linear_solver_bench PRIVATE softik_bench_data softik::solvers
    Ceres::ceres benchmark::benchmark)
  softik_target_defaults(lm_linear_solver_bench)

  add_executable(softik_train_bench softik_train_bench.cc)
  target_link_libraries(softik_train_bench PRIVATE softik::solvers CLI11::CLI11
    nlohmann_json::nlohmann_json)
  softik_target_defaults(softik_train_bench)
endif()

if(TARGET softik::studies AND TARGET softik::solvers)
  add_executable(sweep_bench sweep_bench.cc)
  target_link_libraries(sweep_bench PRIVATE softik_bench_data softik::studies
    benchmark::benchmark)
  softik_target_defaults(sweep_bench)
endif()

# The simulated rig: one equilibrium solve and whole collections (hw/).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim_rig_bench.cc)
  add_executable(softik_sim_rig_bench sim_rig_bench.cc)
  target_link_libraries(softik_sim_rig_bench PRIVATE softik::hw benchmark::benchmark_main)
  softik_target_defaults(softik_sim_rig_bench)
endif()

# Reading large samples files: memory per row and time (core/dataset.h).
add_executable(softik_large_file_bench large_file_bench.cc)
target_link_libraries(softik_large_file_bench PRIVATE softik::core benchmark::benchmark)
softik_target_defaults(softik_large_file_bench)
