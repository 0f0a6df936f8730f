build/release/tests/chip/firmware/core/abi.cpp.o: \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/abi.cpp
