// TWI (I2C) master driver, polled, every wait bounded: a missing or stuck chip returns an
// error instead of hanging the board.
#pragma once

#include <stdint.h>

// What a transfer ended with.
typedef enum {
    TWI_OK = 0,
    TWI_NACK_ADDRESS, // nobody acknowledged the chip's address: chip missing or unpowered
    TWI_NACK_DATA,    // the chip refused a byte
    TWI_TIMEOUT,      // the bus did not finish a step in time (held low, no pull-ups)
    TWI_BUS_ERROR     // any other status
} twi_result;

// 400 kHz (TWBR 12, prescaler 1 at 16 MHz), internal pull-ups on as a fallback (the GY-80 has
// its own).
void twi_init(void);
// Writes value to register reg of the chip at 7-bit address.
twi_result twi_write_register(uint8_t address, uint8_t reg, uint8_t value);
// Reads n bytes starting at register reg (the caller sets any auto-increment bit in reg).
twi_result twi_read_registers(uint8_t address, uint8_t reg, uint8_t* out, uint8_t n);
// Reads n bytes from where the chip's register pointer stands (no pointer write).
twi_result twi_read_current(uint8_t address, uint8_t* out, uint8_t n);
// Short words for a status line ("no ACK", "timeout", ...).
const char* twi_result_text(twi_result r);
