build/release/tests/chip/firmware/core/wiring_digital.c.o: \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/wiring_digital.c \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/wiring_private.h \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/Arduino.h \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/binary.h \
 /usr/share/arduino/hardware/arduino/avr/variants/mega/pins_arduino.h
