# Builds of the car board's firmware.
#   make host    the protocol core as a shared library for the host (ctypes tests, simulated car)
#   make avr     the bare ATmega2560 image (build/ftl_car.elf, build/ftl_car.hex)
#   make simavr  the simavr runner with the UART on a pty (build/ftl_simavr)
# The Arduino sketch is ftl_car/ftl_car.ino (Arduino IDE or arduino-cli, board "Arduino Mega 2560").
CC ?= cc
BUILD ?= build
CORE = ftl_car/ftl_protocol.c ftl_car/ftl_protocol.h

host: $(BUILD)/libftl_protocol.so
avr: $(BUILD)/ftl_car.elf $(BUILD)/ftl_car.hex
simavr: $(BUILD)/ftl_simavr

$(BUILD)/libftl_protocol.so: $(CORE)
	mkdir -p $(BUILD)
	$(CC) -std=c99 -O2 -Wall -Wextra -Werror -shared -fPIC -o $@ ftl_car/ftl_protocol.c

$(BUILD)/ftl_car.elf: avr/main.c $(CORE)
	mkdir -p $(BUILD)
	avr-gcc -mmcu=atmega2560 -DF_CPU=16000000UL -std=gnu99 -Os -Wall -Wextra -Werror -o $@ avr/main.c ftl_car/ftl_protocol.c

$(BUILD)/ftl_car.hex: $(BUILD)/ftl_car.elf
	avr-objcopy -O ihex -R .eeprom $< $@

$(BUILD)/ftl_simavr: sim/ftl_simavr.c
	mkdir -p $(BUILD)
	$(CC) -O2 -Wall -I/usr/include/simavr -I/usr/include/simavr/parts -o $@ sim/ftl_simavr.c -lsimavr -lsimavrparts -lelf -lpthread -lutil

.PHONY: host avr simavr
