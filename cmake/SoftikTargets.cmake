# Helpers that give every softik target the same language level, warnings and
# sanitizer flags, all target-scoped.

function(softik_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  # GCC 12 reports false -Wrestrict positives on std::string concatenation at
  # -O2 and above (GCC bug 105329), so that one warning is off there.
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic
    $<$<BOOL:${SOFTIK_WERROR}>:-Werror>
    $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)
  if(SOFTIK_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
      -fno-sanitize-recover=undefined)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
  # The fuzz build (tests/fuzz): coverage instrumentation for libFuzzer and
  # the sanitizers in every library; only the harnesses link the fuzzer's main.
  if(SOFTIK_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
      -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

# softik_library(<folder> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Defines softik_<folder>, aliased softik::<folder>, headers included from the
# repository root ("core/dataset.h").
function(softik_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(softik_${name} STATIC ${ARG_SOURCES})
  add_library(softik::${name} ALIAS softik_${name})
  set_target_properties(softik_${name} PROPERTIES EXPORT_NAME ${name}
    POSITION_INDEPENDENT_CODE ON)
  target_include_directories(softik_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/softik>)
  target_link_libraries(softik_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  softik_target_defaults(softik_${name})
  install(TARGETS softik_${name} EXPORT softikTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  # The folder's top-level headers only: a subfolder internal/ holds headers
  # private to the library (e.g. studies/internal/), never installed.
  file(GLOB headers RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
  install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/softik/${name})
endfunction()

# softik_test(<name> SOURCES ... DEPS ...): one GoogleTest executable under ctest.
function(softik_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SOFTIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SOFTIK_BINARY_DIR="${PROJECT_BINARY_DIR}")
  softik_target_defaults(${name})
  include(GoogleTest)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "SOFTIK_EXE=$<TARGET_FILE:softik>")
endfunction()

# Generates version_info.h (private to core/version.cc) with the project
# version and the git revision: at configure time, and again at every build
# (target softik_version_info, cmake/GitRevision.cmake), so an incremental
# build after a commit names that commit. The file changes only when the
# revision does.
function(softik_version_header)
  set(out ${PROJECT_BINARY_DIR}/generated/version_info.h)
  set(args -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${out} -DVERSION=${PROJECT_VERSION}
    -DTEMPLATE=${PROJECT_SOURCE_DIR}/cmake/version_info.h.in)
  execute_process(COMMAND ${CMAKE_COMMAND} ${args} -P ${PROJECT_SOURCE_DIR}/cmake/GitRevision.cmake)
  add_custom_target(softik_version_info
    COMMAND ${CMAKE_COMMAND} ${args} -P ${PROJECT_SOURCE_DIR}/cmake/GitRevision.cmake
    BYPRODUCTS ${out}
    COMMENT "" VERBATIM)
endfunction()
