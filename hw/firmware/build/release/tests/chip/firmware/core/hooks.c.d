build/release/tests/chip/firmware/core/hooks.c.o: \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/hooks.c
