# Builds the softik valve firmware for an Arduino Mega 2560 with Debian's AVR
# toolchain (apt-get install gcc-avr avr-libc arduino-core-avr), no IDE and no
# CMake. Our own files build with -Wall -Wextra -Werror; the Arduino core
# with its usual flags.
#
#   make -C hw/firmware                     # -> build/softik_valves.hex, prints the size
#   make -C hw/firmware flash PORT=/dev/ttyACM0   # needs avrdude
#   make -C hw/firmware clean

ARDUINO_DIR ?= /usr/share/arduino/hardware/arduino/avr
CORE_DIR := $(ARDUINO_DIR)/cores/arduino
VARIANT_DIR := $(ARDUINO_DIR)/variants/mega
BUILD ?= build
PORT ?= /dev/ttyACM0
SKETCH := softik_valves

CC := avr-gcc
CXX := avr-g++
OBJCOPY := avr-objcopy
SIZE := avr-size

# Serial buffers: 256 bytes received (the core's default is 64), so a host
# may send up to 255 bytes of requests ahead of their replies (hw/PROTOCOL.md);
# 128 bytes to send, so a reply rarely waits. Both the core and the sketch
# must see the same sizes.
MCU_FLAGS := -mmcu=atmega2560 -DF_CPU=16000000L -DARDUINO=10807 -DARDUINO_AVR_MEGA2560 \
             -DARDUINO_ARCH_AVR -DSERIAL_RX_BUFFER_SIZE=256 -DSERIAL_TX_BUFFER_SIZE=128
COMMON := -Os -g -ffunction-sections -fdata-sections -MMD $(MCU_FLAGS) -I$(CORE_DIR) -I$(VARIANT_DIR)
CORE_CFLAGS := $(COMMON) -std=gnu11 -w
# Debian's avr-libc lacks DECIMAL_DIG, which WString.cpp of arduino-core-avr
# 1.8.7 uses: 9 digits for AVR's 32-bit double.
CORE_CXXFLAGS := $(COMMON) -std=gnu++11 -w -fno-exceptions -fno-threadsafe-statics -fpermissive \
                 -DDECIMAL_DIG=9
OUR_CXXFLAGS := $(COMMON) -std=gnu++11 -Wall -Wextra -Werror -fno-exceptions -fno-rtti \
                -fno-threadsafe-statics
LDFLAGS := -Os -Wl,--gc-sections -mmcu=atmega2560

CORE_C := $(wildcard $(CORE_DIR)/*.c)
CORE_CPP := $(wildcard $(CORE_DIR)/*.cpp)
CORE_S := $(wildcard $(CORE_DIR)/*.S)
CORE_OBJ := $(patsubst $(CORE_DIR)/%,$(BUILD)/core/%.o,$(CORE_C) $(CORE_CPP) $(CORE_S))
OUR_OBJ := $(BUILD)/$(SKETCH).ino.o $(BUILD)/controller.cpp.o

# Every object depends on the flags it was built with: a change of flags (the
# serial buffer sizes above, say) rebuilds everything, core included.
FLAGS_STAMP := $(BUILD)/flags.txt
FLAGS_NOW := $(CC) $(CXX) $(CORE_CFLAGS) $(CORE_CXXFLAGS) $(OUR_CXXFLAGS) $(LDFLAGS)
$(shell mkdir -p $(BUILD) && if [ "$$(cat $(FLAGS_STAMP) 2>/dev/null)" != "$(FLAGS_NOW)" ]; then \
  echo "$(FLAGS_NOW)" > $(FLAGS_STAMP); fi)

all: $(BUILD)/$(SKETCH).hex
	$(SIZE) --mcu=atmega2560 -C $(BUILD)/$(SKETCH).elf 2>/dev/null || $(SIZE) $(BUILD)/$(SKETCH).elf

$(BUILD)/core/%.c.o: $(CORE_DIR)/%.c $(FLAGS_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(CORE_CFLAGS) -c $< -o $@
$(BUILD)/core/%.cpp.o: $(CORE_DIR)/%.cpp $(FLAGS_STAMP)
	@mkdir -p $(dir $@)
	$(CXX) $(CORE_CXXFLAGS) -c $< -o $@
$(BUILD)/core/%.S.o: $(CORE_DIR)/%.S $(FLAGS_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(CORE_CFLAGS) -x assembler-with-cpp -c $< -o $@

# The sketch is C++ with Arduino.h already included (no generated prototypes needed).
$(BUILD)/$(SKETCH).ino.o: $(SKETCH)/$(SKETCH).ino $(SKETCH)/controller.h $(FLAGS_STAMP)
	@mkdir -p $(dir $@)
	$(CXX) $(OUR_CXXFLAGS) -I$(SKETCH) -x c++ -c $< -o $@
$(BUILD)/controller.cpp.o: $(SKETCH)/controller.cpp $(SKETCH)/controller.h $(SKETCH)/crc16.h \
                           $(FLAGS_STAMP)
	@mkdir -p $(dir $@)
	$(CXX) $(OUR_CXXFLAGS) -I$(SKETCH) -c $< -o $@

$(BUILD)/core.a: $(CORE_OBJ)
	rm -f $@
	avr-gcc-ar rcs $@ $^ 2>/dev/null || avr-ar rcs $@ $^

$(BUILD)/$(SKETCH).elf: $(OUR_OBJ) $(BUILD)/core.a $(FLAGS_STAMP)
	$(CC) $(LDFLAGS) -o $@ $(OUR_OBJ) $(BUILD)/core.a -lm

$(BUILD)/$(SKETCH).hex: $(BUILD)/$(SKETCH).elf
	$(OBJCOPY) -O ihex -R .eeprom $< $@

flash: $(BUILD)/$(SKETCH).hex
	avrdude -p atmega2560 -c wiring -P $(PORT) -b 115200 -D -U flash:w:$<:i

clean:
	rm -rf $(BUILD)

-include $(wildcard $(BUILD)/*.d $(BUILD)/core/*.d)
.PHONY: all flash clean
