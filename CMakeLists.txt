cmake_minimum_required(VERSION 3.25)
project(softik VERSION 0.1.0 DESCRIPTION "Inverse kinematics of three-chamber soft actuators"
        LANGUAGES CXX)

option(SOFTIK_WERROR "Treat compiler warnings as errors" OFF)
option(SOFTIK_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SOFTIK_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SOFTIK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SOFTIK_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; the libraries get fuzzer coverage, ASan and UBSan)" OFF)
if(SOFTIK_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SOFTIK_FUZZ needs clang (libFuzzer): configure with the fuzz preset (clang++-14)")
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(SoftikTargets)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED CONFIG)
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d imgcodecs videoio)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

softik_version_header()

# One library per folder; dependencies point one way (DESIGN.md):
# core <- models <- {solvers, calibration} <- studies <- app, and hw <- core.
foreach(dir core models solvers calibration hw studies app)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The suites and benchmarks need their packages (scripts/setup's test group);
# without them the executable and its plugin still build (the quick start's
# study installs the build group only).
if(SOFTIK_BUILD_TESTS)
  find_package(GTest QUIET)
  if(GTest_FOUND)
    enable_testing()
    add_subdirectory(tests)
  else()
    message(STATUS "tests not built: GoogleTest not found (scripts/setup installs it)")
  endif()
endif()
if(SOFTIK_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "benchmarks not built: Google Benchmark not found (scripts/setup installs it)")
  endif()
endif()

# The libFuzzer harnesses (scripts/fuzz runs them).
if(SOFTIK_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Installable package: find_package(softik) gives softik::core, softik::models, ...
include(CMakePackageConfigHelpers)
install(EXPORT softikTargets NAMESPACE softik:: FILE softikTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/softik)
configure_package_config_file(cmake/softikConfig.cmake.in
  ${PROJECT_BINARY_DIR}/softikConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/softik)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/softikConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/softikConfig.cmake ${PROJECT_BINARY_DIR}/softikConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/softik)

# The Debian package (scripts/package).
include(SoftikPackaging)
