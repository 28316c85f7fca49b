# IMUTester firmware for an ATmega328P at 16 MHz (Arduino Uno / Nano), plain avr-gcc + avr-libc.
#   make                      builds $(BUILD)/imutester.elf and .hex, prints flash and RAM use
#   make upload PORT=/dev/ttyUSB0 [PROGRAMMER=arduino] [UPLOAD_BAUD=115200]
#                             flashes the .hex with avrdude through the Arduino bootloader
#                             (Uno: 115200; an old Nano bootloader: UPLOAD_BAUD=57600)
#   make BAUD=1000000         another default baud rate (115200, 250000, 500000, 1000000)
MCU ?= atmega328p
F_CPU ?= 16000000UL
BAUD ?= 115200
BUILD ?= build
PORT ?= /dev/ttyUSB0
PROGRAMMER ?= arduino
UPLOAD_BAUD ?= 115200

CC = avr-gcc
OBJCOPY = avr-objcopy
SIZE = avr-size
# -flto: the small accessors (twi_busy, uart_rx_pending, ...) that the main loop tests at every
# wake-up, some 75 a poll, are inlined across files.
CFLAGS = -mmcu=$(MCU) -DF_CPU=$(F_CPU) -DDEFAULT_BAUD=$(BAUD)UL -Os -std=gnu11 -Wall -Wextra \
         -Werror -ffunction-sections -fdata-sections -flto -g
LDFLAGS = -mmcu=$(MCU) -Os -flto -Wall -Wextra -Werror -Wl,--gc-sections

SOURCES = $(wildcard imutester/*.c)
HEADERS = $(wildcard imutester/*.h)
OBJECTS = $(patsubst imutester/%.c,$(BUILD)/%.o,$(SOURCES))

all: $(BUILD)/imutester.hex size

$(BUILD)/%.o: imutester/%.c $(HEADERS) Makefile
	@mkdir -p $(BUILD)
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/imutester.elf: $(OBJECTS)
	$(CC) $(LDFLAGS) $^ -o $@

$(BUILD)/imutester.hex: $(BUILD)/imutester.elf
	$(OBJCOPY) -O ihex -R .eeprom $< $@

size: $(BUILD)/imutester.elf
	@$(SIZE) --format=avr --mcu=$(MCU) $< | grep -E 'Program|Data'

upload: $(BUILD)/imutester.hex
	avrdude -p $(MCU) -c $(PROGRAMMER) -P $(PORT) -b $(UPLOAD_BAUD) -D -U flash:w:$<:i

clean:
	rm -rf $(BUILD)

.PHONY: all size upload clean
