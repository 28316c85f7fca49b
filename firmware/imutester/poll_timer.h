// The polling clock: Timer1 counts half microseconds (prescaler 8 at 16 MHz) and raises a poll
// at exactly the commanded rate (a fractional period is spread over the polls, Bresenham style),
// independent of how long a poll's I2C and serial work take.
#pragma once

#include <stdint.h>

// Starts the clock at rate_mhz (millihertz, 100 = 0.1 Hz .. 10000000 = 10 kHz).
void poll_timer_init(uint32_t rate_mhz);
// Sets a new rate; it applies from the poll after the next one.
void poll_timer_set_rate(uint32_t rate_mhz);
// Polls due so far (1 after the first period) and the board time of the latest, in microseconds
// since power-up (wrapping at 2^32 like Arduino micros()).
// Clears poll_timer_fired.
void poll_timer_latest(uint32_t* polls, uint32_t* t_us);
// Set by the timer at each poll: a one-byte test for the main loop, which wakes at every
// serial interrupt too (every 10 us at 1 Mbaud) and must go back to sleep quickly.
extern volatile uint8_t poll_timer_fired;
