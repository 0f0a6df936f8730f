build/release/tests/chip/firmware/controller.cpp.o: \
 softik_valves/controller.cpp softik_valves/controller.h \
 softik_valves/crc16.h
