// The polling clock: Timer1 counts half microseconds (prescaler 8 at 16 MHz) and raises a poll
// at exactly the commanded rate (a fractional period is spread over the polls, Bresenham style),
// independent of how long a poll's I2C and serial work take; the read starts in its interrupt.
#pragma once

#include <stdint.h>

// Starts the clock at rate_mhz (millihertz, 100 = 0.1 Hz .. 10000000 = 10 kHz).
void poll_timer_init(uint32_t rate_mhz);
// Sets a new rate; it applies from the poll after the next one.
void poll_timer_set_rate(uint32_t rate_mhz);
// At each poll the timer's interrupt calls sensors_poll_due(poll, t_us) (sensors.h): poll counts
// from 1 (the first period), t_us is the board's time of the poll in microseconds since power-up
// (wrapping at 2^32 like Arduino micros()).
