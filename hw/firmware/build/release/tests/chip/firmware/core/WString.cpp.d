build/release/tests/chip/firmware/core/WString.cpp.o: \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/WString.cpp \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/WString.h
