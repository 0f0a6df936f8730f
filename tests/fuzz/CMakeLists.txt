# libFuzzer harnesses (SOFTIK_FUZZ=ON, the fuzz preset; scripts/fuzz runs
# them): fuzz_<target>, one per reader, each linking the libraries it needs.
# The libraries are instrumented by softik_target_defaults; the harnesses
# link libFuzzer's main. Target softik_fuzz builds them all and the seed
# corpora in corpus/<target>.

# softik_fuzzer(<target> DEPS ... [SOURCES ...])
function(softik_fuzzer target)
  cmake_parse_arguments(ARG "" "" "DEPS;SOURCES" ${ARGN})
  add_executable(fuzz_${target} fuzz_${target}.cc ${ARG_SOURCES})
  target_link_libraries(fuzz_${target} PRIVATE ${ARG_DEPS})
  target_include_directories(fuzz_${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  softik_target_defaults(fuzz_${target})
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  add_dependencies(softik_fuzz fuzz_${target})
endfunction()

add_custom_target(softik_fuzz)

set(firmware_dir ${PROJECT_SOURCE_DIR}/hw/firmware/softik_valves)
softik_fuzzer(csv DEPS softik::core)
softik_fuzzer(model_file DEPS softik::models)
softik_fuzzer(protocol DEPS softik::hw)
softik_fuzzer(firmware_line DEPS softik::hw SOURCES ${firmware_dir}/controller.cpp)
target_include_directories(fuzz_firmware_line PRIVATE ${firmware_dir})
softik_fuzzer(tracker DEPS softik::hw)
softik_fuzzer(cameras DEPS softik::hw)

# The seed corpora, written by a program that uses softik's own writers and
# reads the repository's files (tests/fuzz/make_seeds.cc).
add_executable(softik_fuzz_seeds make_seeds.cc)
target_link_libraries(softik_fuzz_seeds PRIVATE softik::models softik::hw)
softik_target_defaults(softik_fuzz_seeds)
target_link_options(softik_fuzz_seeds PRIVATE -fsanitize=fuzzer-no-link)
set(corpus ${PROJECT_BINARY_DIR}/corpus)
add_custom_command(OUTPUT ${corpus}/.stamp
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${corpus}
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0 $<TARGET_FILE:softik_fuzz_seeds>
          ${PROJECT_SOURCE_DIR} ${corpus}
  COMMAND ${CMAKE_COMMAND} -E touch ${corpus}/.stamp
  DEPENDS softik_fuzz_seeds ${PROJECT_SOURCE_DIR}/hw/PROTOCOL.md
          ${PROJECT_SOURCE_DIR}/bench/results/samples.csv
          ${PROJECT_SOURCE_DIR}/tests/studies/golden/sample.table1.csv
  COMMENT "Writing the fuzz seed corpora (corpus/<target>)" VERBATIM)
add_custom_target(softik_fuzz_corpus DEPENDS ${corpus}/.stamp)
add_dependencies(softik_fuzz softik_fuzz_corpus)
