// TWI (I2C) master driver, interrupt-driven: the TWI interrupt runs a transfer list (a table of
// bus steps for one or more chips) while the CPU sleeps or does other work. Every step is
// bounded by a watchdog (Timer2, about 1 ms), so a missing chip is a NACK and a stuck bus a
// timeout with bus recovery, never a hang.
#pragma once

#include <stdbool.h>
#include <stdint.h>

// What a transfer ended with.
typedef enum {
    TWI_OK = 0,
    TWI_NACK_ADDRESS, // nobody acknowledged the chip's address: chip missing or unpowered
    TWI_NACK_DATA,    // the chip refused a byte
    TWI_TIMEOUT,      // the bus did not finish a step in time (held low, no pull-ups)
    TWI_BUS_ERROR     // any other status
} twi_result;

// The kinds of step in a transfer list.
typedef enum {
    TWI_STEP_START,   // START (repeated START inside a transfer), then the address byte value
    TWI_STEP_SEND,    // one data byte, value
    TWI_STEP_RECEIVE, // value bytes (1 or more) into the list's data: ACK each but the last
    TWI_STEP_STOP,    // STOP: ends a transfer, whose result goes to the list's next result
    TWI_STEP_END      // ends the list
} twi_step_kind;

// One step of a transfer list.
typedef struct {
    uint8_t kind;  // twi_step_kind
    uint8_t value; // START: address << 1 | R/W; SEND: the byte; RECEIVE: the count
} twi_step;

// A transfer list: transfers (START ... STOP) one after the other, then END. A transfer that
// fails (NACK, timeout, bus error) is stopped and its remaining steps skipped (the data it did
// not receive keep their place, unchanged) and the list goes on with the next transfer.
// Hazard: the list and what it points to are the interrupt's until twi_busy() is false.
typedef struct {
    const twi_step* steps;
    uint8_t* data;       // RECEIVE steps fill it in order
    twi_result* results; // one per transfer, in order
} twi_list;

// 400 kHz (TWBR 12, prescaler 1 at 16 MHz), internal pull-ups on as a fallback (the GY-80 has
// its own).
void twi_init(void);
// Starts running list in the interrupts; false (and nothing started) while another list runs.
bool twi_start(const twi_list* list);
// True while a list runs.
bool twi_busy(void);
// Runs list to its end, sleeping meanwhile (set-up and commands; waits for a running list
// first).
void twi_run(const twi_list* list);
// Writes value to register reg of the chip at 7-bit address.
twi_result twi_write_register(uint8_t address, uint8_t reg, uint8_t value);
// Reads n bytes (1 or more) starting at register reg (the caller sets any auto-increment bit in
// reg).
twi_result twi_read_registers(uint8_t address, uint8_t reg, uint8_t* out, uint8_t n);
// Short words for a status line ("no ACK", "timeout", ...).
const char* twi_result_text(twi_result r);
