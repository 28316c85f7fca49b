#include "poll_timer.h"

#include "sensors.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#define TICKS_PER_SECOND_X1000 2000000000UL // half microseconds per second, times 1000

// The board's clock at the start of the current timer chunk: whole microseconds (wrapping at
// 2^32 like Arduino micros()) and a half-microsecond tick; 32-bit only, the ISR stays short.
static volatile uint32_t elapsed_us;
static volatile uint8_t elapsed_half;
static volatile uint32_t chunk;     // ticks of the current chunk (OCR1A + 1)
static volatile uint32_t remaining; // ticks to the next poll, this chunk included
static volatile uint32_t polls;
// The period (ticks) as whole part and fraction (numerator over rate_mhz).
static volatile uint32_t period_whole;
static volatile uint32_t period_fraction;
static volatile uint32_t period_denominator;
static volatile uint32_t fraction_sum;

static void set_period(uint32_t rate_mhz) {
    period_whole = TICKS_PER_SECOND_X1000 / rate_mhz;
    period_fraction = TICKS_PER_SECOND_X1000 % rate_mhz;
    period_denominator = rate_mhz;
    fraction_sum = 0;
}

static uint32_t next_period(void) {
    uint32_t p = period_whole;
    fraction_sum += period_fraction;
    if (fraction_sum >= period_denominator) {
        fraction_sum -= period_denominator;
        ++p;
    }
    return p;
}

// A chunk of at most 60000 ticks (OCR1A is 16 bits); never leaves a tail too short to set up.
static uint32_t next_chunk(uint32_t left) {
    if (left <= 60000UL) {
        return left;
    }
    if (left < 100000UL) {
        return left / 2;
    }
    return 50000UL;
}

void poll_timer_init(uint32_t rate_mhz) {
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
        set_period(rate_mhz);
        elapsed_us = 0;
        elapsed_half = 0;
        polls = 0;
        remaining = next_period();
        chunk = next_chunk(remaining);
        TCCR1A = 0;
        TCNT1 = 0;
        OCR1A = (uint16_t)(chunk - 1);
        TIMSK1 = _BV(OCIE1A);
        TCCR1B = _BV(WGM12) | _BV(CS11); // CTC on OCR1A, clk/8
    }
}

void poll_timer_set_rate(uint32_t rate_mhz) {
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
        set_period(rate_mhz);
    }
}

ISR(TIMER1_COMPA_vect) {
    // The counter restarted at 0 on this match: the next chunk is already running, and OCR1A is
    // rewritten long before it can reach the new value (the shortest chunk is 100 us).
    const uint32_t ticks = chunk;
    elapsed_us += ticks >> 1;
    if (ticks & 1) {
        if (++elapsed_half == 2) {
            elapsed_half = 0;
            ++elapsed_us;
        }
    }
    remaining -= ticks;
    const bool due = remaining == 0;
    if (due) {
        ++polls;
        remaining = next_period();
    }
    chunk = next_chunk(remaining);
    OCR1A = (uint16_t)(chunk - 1);
    if (due) {
        // The read starts here, not in the main loop: a line being built never delays it.
        sensors_poll_due(polls, elapsed_us);
    }
}
