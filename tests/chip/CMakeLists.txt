# The valve firmware's ELF on an emulated ATmega2560 (Debian's libsimavr):
# ChipTest.* speaks to it over its UART, FirmwareEndToEnd.* puts it behind a
# pty for the softik executable. Needs avr-g++, avr-libc, arduino-core-avr,
# simavr and libsimavr-dev (scripts/setup, group test); without them these
# tests are left out and the configure says so.
find_program(SOFTIK_AVR_GXX avr-g++)
find_program(SOFTIK_MAKE NAMES make gmake)
find_path(SOFTIK_SIMAVR_INCLUDE simavr/sim_avr.h)
find_library(SOFTIK_SIMAVR_LIB simavr)
set(arduino_core /usr/share/arduino/hardware/arduino/avr/cores/arduino)
if(NOT SOFTIK_AVR_GXX OR NOT SOFTIK_MAKE OR NOT SOFTIK_SIMAVR_INCLUDE OR NOT SOFTIK_SIMAVR_LIB
   OR NOT EXISTS ${arduino_core}/Arduino.h)
  message(STATUS "softik: emulated-chip tests (tests/chip) off: they need avr-g++, "
                 "arduino-core-avr, simavr and libsimavr-dev (scripts/setup --install)")
  return()
endif()
message(STATUS "softik: emulated-chip tests (tests/chip) on: ${SOFTIK_SIMAVR_LIB}, ${SOFTIK_AVR_GXX}")

# The firmware, built by its own Makefile with the AVR toolchain.
set(fw_dir ${PROJECT_SOURCE_DIR}/hw/firmware)
set(fw_build ${CMAKE_CURRENT_BINARY_DIR}/firmware)
set(fw_elf ${fw_build}/softik_valves.elf)
file(GLOB fw_sources ${fw_dir}/softik_valves/*)
add_custom_command(OUTPUT ${fw_elf}
  COMMAND ${SOFTIK_MAKE} -s -C ${fw_dir} BUILD=${fw_build} ${fw_build}/softik_valves.elf
  DEPENDS ${fw_sources} ${fw_dir}/Makefile
  COMMENT "Building the valve firmware for the ATmega2560"
  VERBATIM)
add_custom_target(softik_firmware_elf DEPENDS ${fw_elf})

softik_test(softik_chip_test
  SOURCES sim_chip.cc chip_test.cc end_to_end_test.cc
  DEPS softik::hw softik_testing ${SOFTIK_SIMAVR_LIB} ${OpenCV_LIBS})
target_include_directories(softik_chip_test SYSTEM PRIVATE ${SOFTIK_SIMAVR_INCLUDE})
target_include_directories(softik_chip_test PRIVATE ${fw_dir}/softik_valves)
target_compile_definitions(softik_chip_test PRIVATE SOFTIK_FIRMWARE_ELF="${fw_elf}")
add_dependencies(softik_chip_test softik_firmware_elf softik)
