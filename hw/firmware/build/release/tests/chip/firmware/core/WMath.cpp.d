build/release/tests/chip/firmware/core/WMath.cpp.o: \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/WMath.cpp
