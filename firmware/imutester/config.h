// The firmware's version and the settings a freshly flashed board starts with.
#pragma once

#define FW_VERSION "imutester-fw-1.0"

// Serial link: 8N1 at this rate unless EEPROM byte 0 selects another (see uart_baud_from_eeprom).
// 115200 is what the desktop app and most terminals assume; 250000, 500000 and 1000000 are exact
// on a 16 MHz AVR and carry higher polling rates (docs/protocol.md, "The firmware's figures").
#ifndef DEFAULT_BAUD
#define DEFAULT_BAUD 115200UL
#endif

// Polling rate in millihertz (100 Hz is sustained at 115200 baud with room to spare).
#define DEFAULT_POLL_MHZ 100000UL

// Sensor defaults: the codes of the chips' own registers (see sensors.c).
#define DEFAULT_ACCEL_ODR_INDEX 5   // 100 Hz (BW_RATE rate code 0x0A)
#define DEFAULT_ACCEL_RANGE_INDEX 3 // +-16 g
#define DEFAULT_GYRO_ODR_INDEX 0    // 100 Hz
#define DEFAULT_GYRO_RANGE_INDEX 0  // 250 dps
#define DEFAULT_MAG_ODR_INDEX 4     // 15 Hz
#define DEFAULT_MAG_RANGE_INDEX 1   // 1.3 Ga (1090 LSB/gauss)
