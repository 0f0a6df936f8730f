build/release/tests/chip/firmware/core/wiring_pulse.S.o: \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/wiring_pulse.S
