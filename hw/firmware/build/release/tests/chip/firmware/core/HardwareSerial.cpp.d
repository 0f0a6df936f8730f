build/release/tests/chip/firmware/core/HardwareSerial.cpp.o: \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/HardwareSerial.cpp \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/Arduino.h \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/binary.h \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/WCharacter.h \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/WString.h \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/HardwareSerial.h \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/Stream.h \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/Print.h \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/Printable.h \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/USBAPI.h \
 /usr/share/arduino/hardware/arduino/avr/variants/mega/pins_arduino.h \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/HardwareSerial_private.h \
 /usr/share/arduino/hardware/arduino/avr/cores/arduino/wiring_private.h
