build/release/tests/chip/firmware/core/new.cpp.o: \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/new.cpp \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/new.h \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/new
