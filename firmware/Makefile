# Builds of the car board's firmware.
#   make host    the protocol core as a shared library for the host (ctypes tests, simulated car)
#   make avr     the bare ATmega2560 image (build/ftl_car.elf, build/ftl_car.hex)
#   make simavr  the simavr runner with the UART on a pty (build/ftl_simavr)
#   make check   static analysis: cppcheck with its MISRA C:2012 addon on the protocol core (deviations and
#                 their reasons in misra-suppressions.txt), its general checks on every C file
#   make avr-test the image with test hooks (build/ftl_car_test.elf: a frame that hangs the loop, for the
#                 watchdog test); never flash it
# The Arduino sketch is ftl_car/ftl_car.ino (Arduino IDE or arduino-cli, board "Arduino Mega 2560").
CC ?= cc
BUILD ?= build
CORE = ftl_car/ftl_protocol.c ftl_car/ftl_protocol.h

host: $(BUILD)/libftl_protocol.so
avr: $(BUILD)/ftl_car.elf $(BUILD)/ftl_car.hex
avr-test: $(BUILD)/ftl_car_test.elf
simavr: $(BUILD)/ftl_simavr

$(BUILD)/libftl_protocol.so: $(CORE)
	mkdir -p $(BUILD)
	$(CC) -std=c11 -O2 -Wall -Wextra -Werror -shared -fPIC -o $@ ftl_car/ftl_protocol.c

$(BUILD)/ftl_car.elf: avr/main.c $(CORE)
	mkdir -p $(BUILD)
	avr-gcc -mmcu=atmega2560 -DF_CPU=16000000UL -std=gnu11 -Os -Wall -Wextra -Werror -o $@ avr/main.c ftl_car/ftl_protocol.c

$(BUILD)/ftl_car_test.elf: avr/main.c $(CORE)
	mkdir -p $(BUILD)
	avr-gcc -mmcu=atmega2560 -DF_CPU=16000000UL -DFTL_TEST_HOOKS -std=gnu11 -Os -Wall -Wextra -Werror -o $@ avr/main.c ftl_car/ftl_protocol.c

$(BUILD)/ftl_car.hex: $(BUILD)/ftl_car.elf
	avr-objcopy -O ihex -R .eeprom $< $@

$(BUILD)/ftl_simavr: sim/ftl_simavr.c
	mkdir -p $(BUILD)
	$(CC) -std=gnu11 -O2 -Wall -Wextra -Werror -I/usr/include/simavr -I/usr/include/simavr/parts -o $@ sim/ftl_simavr.c -lsimavr -lsimavrparts -lelf -lpthread -lutil

CPPCHECK = cppcheck --std=c11 --quiet --error-exitcode=1 --inline-suppr --enable=warning,style,performance,portability

check:
	$(CPPCHECK) --addon=misra --suppressions-list=misra-suppressions.txt ftl_car/ftl_protocol.c
	$(CPPCHECK) -D__AVR_ATmega2560__ -DF_CPU=16000000UL -I/usr/lib/avr/include --suppress=missingIncludeSystem \
	    avr/main.c
	$(CPPCHECK) --suppress=missingIncludeSystem sim/ftl_simavr.c

.PHONY: host avr avr-test simavr check
