#include "twi.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <stddef.h>
#include <util/atomic.h>
#include <util/delay.h>
#include <util/twi.h>

// The step watchdog: Timer2 in CTC, clk/1024 (64 us a tick), OCR2A 15: a step that has not
// ended 1.02 ms after it began is a timeout (a byte at 400 kHz is 22.5 us).
#define WATCHDOG_CLOCK (_BV(CS22) | _BV(CS21) | _BV(CS20))
#define WATCHDOG_TICKS 15
// A STOP takes about 2.5 us on the bus; a loop turn is about 5 cycles, so this allows 60 us.
#define STOP_SPIN_LIMIT 200U

// The running list's state. Hazard: written by the TWI and Timer2 interrupts while running is
// true, by twi_start (interrupts off) otherwise.
static const twi_step* step; // the step on the bus
static uint8_t* rx;          // where the next received byte goes
static twi_result* result;   // the current transfer's result
static uint8_t left;         // RECEIVE: bytes still to come
static bool address_sent;    // START: the START is done, the address byte is on the bus
static volatile bool running;

void twi_init(void) {
    PORTC |= _BV(PC4) | _BV(PC5);
    TWSR = 0;                                          // prescaler 1
    TWBR = (uint8_t)((F_CPU / 400000UL - 16UL) / 2UL); // 12
    TWCR = _BV(TWEN);
    TCCR2A = _BV(WGM21);
    OCR2A = WATCHDOG_TICKS;
    TIMSK2 = _BV(OCIE2A);
}

// The steps below are inlined into the interrupts: a call in an interrupt makes it save every
// call-clobbered register, which doubled the TWI interrupt's 25 runs per poll.
#define INLINE static inline __attribute__((always_inline))

// Starts the next bus step: TWINT cleared, the interrupt on, the given bits; the watchdog restarts.
INLINE void go(uint8_t bits) {
    TCNT2 = 0;
    TWCR = (uint8_t)(_BV(TWINT) | _BV(TWEN) | _BV(TWIE) | bits);
}

INLINE void stop(void) {
    TWCR = _BV(TWINT) | _BV(TWEN) | _BV(TWSTO);
    for (uint8_t n = STOP_SPIN_LIMIT; n > 0 && (TWCR & _BV(TWSTO)); --n) {
    }
}

// Issues steps from the current one on until one waits for the bus, or the list ends.
INLINE void issue(void) {
    for (;;) {
        switch (step->kind) {
        case TWI_STEP_START:
            address_sent = false;
            go(_BV(TWSTA));
            return;
        case TWI_STEP_SEND:
            TWDR = step->value;
            go(0);
            return;
        case TWI_STEP_RECEIVE:
            left = step->value;
            go(left > 1 ? _BV(TWEA) : 0);
            return;
        case TWI_STEP_STOP:
            *result++ = TWI_OK;
            stop();
            ++step;
            break;
        default:
            TCCR2B = 0; // watchdog off
            TWCR = _BV(TWEN);
            running = false;
            return;
        }
    }
}

// Ends the current transfer with r (the bus already stopped or reset) and moves to the first
// step of the next: the bytes it did not receive keep their place.
INLINE void skip_transfer(twi_result r) {
    *result++ = r;
    if (step->kind == TWI_STEP_RECEIVE) {
        rx += left;
    }
    for (++step; step->kind != TWI_STEP_STOP && step->kind != TWI_STEP_END; ++step) {
        if (step->kind == TWI_STEP_RECEIVE) {
            rx += step->value;
        }
    }
    if (step->kind == TWI_STEP_STOP) {
        ++step;
    }
}

// I2C-bus specification (UM10204) 3.1.16, bus clear: with the TWI off, up to nine clock pulses
// on SCL until the chip holding SDA low lets it go, then a STOP. The pins are driven open drain:
// low as outputs at 0, high as inputs with the pull-ups.
static void clear_bus(void) {
    for (uint8_t n = 0; n < 9 && !(PINC & _BV(PC4)); ++n) {
        PORTC &= (uint8_t)~_BV(PC5);
        DDRC |= _BV(PC5);
        _delay_us(5);
        DDRC &= (uint8_t)~_BV(PC5);
        PORTC |= _BV(PC5);
        _delay_us(5);
    }
    PORTC &= (uint8_t) ~(_BV(PC4) | _BV(PC5));
    DDRC |= _BV(PC5); // SCL low
    _delay_us(5);
    DDRC |= _BV(PC4); // SDA low
    _delay_us(5);
    DDRC &= (uint8_t)~_BV(PC5); // SCL high, then SDA high: STOP
    PORTC |= _BV(PC5);
    _delay_us(5);
    DDRC &= (uint8_t)~_BV(PC4);
    PORTC |= _BV(PC4);
    _delay_us(5);
}

ISR(TWI_vect) {
    if (!running) {
        TWCR = _BV(TWEN); // no further interrupt
        return;
    }
    const uint8_t s = TW_STATUS;
    twi_result r = TWI_OK;
    switch (step->kind) {
    case TWI_STEP_START:
        if (!address_sent) {
            if (s != TW_START && s != TW_REP_START) {
                r = TWI_BUS_ERROR;
                break;
            }
            address_sent = true;
            TWDR = step->value;
            go(0);
            return;
        }
        // TW_MT_DATA_ACK / _NACK after an address byte is not what the datasheet says, but
        // simavr 1.6 (the emulated board of the tests) reports them, and Arduino's Wire library
        // accepts them too.
        if (s == TW_MT_SLA_NACK || s == TW_MR_SLA_NACK || s == TW_MT_DATA_NACK) {
            r = TWI_NACK_ADDRESS;
        } else if (s != TW_MT_SLA_ACK && s != TW_MR_SLA_ACK && s != TW_MT_DATA_ACK) {
            r = TWI_BUS_ERROR;
        }
        break;
    case TWI_STEP_SEND:
        if (s != TW_MT_DATA_ACK) {
            r = TWI_NACK_DATA;
        }
        break;
    default: // TWI_STEP_RECEIVE
        if (s != (left > 1 ? TW_MR_DATA_ACK : TW_MR_DATA_NACK)) {
            r = TWI_BUS_ERROR;
            break;
        }
        *rx++ = TWDR;
        if (--left > 0) {
            go(left > 1 ? _BV(TWEA) : 0);
            return;
        }
        break;
    }
    if (r == TWI_OK) {
        ++step;
    } else {
        stop();
        skip_transfer(r);
    }
    issue();
}

// The step watchdog: the step on the bus did not end in time.
ISR(TIMER2_COMPA_vect) {
    if (!running) {
        TCCR2B = 0;
        return;
    }
    // The peripheral may be mid-transfer: switched off, the bus cleared, switched on.
    TWCR = 0;
    TCCR2B = 0;
    // Hazard: the bus clear takes up to 150 us; the serial port and the poll timer are served
    // meanwhile. No TWI or Timer2 interrupt can come: both are off.
    sei();
    clear_bus();
    cli();
    TWCR = _BV(TWEN);
    TIFR2 = _BV(OCF2A);
    TCCR2B = WATCHDOG_CLOCK;
    skip_transfer(TWI_TIMEOUT);
    issue();
}

bool twi_start(const twi_list* list) {
    bool started = false;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
        if (!running) {
            step = list->steps;
            rx = list->data;
            result = list->results;
            running = true;
            TCNT2 = 0;
            TIFR2 = _BV(OCF2A);
            TCCR2B = WATCHDOG_CLOCK;
            issue();
            started = true;
        }
    }
    return started;
}

bool twi_busy(void) {
    return running;
}

// Sleeps until no list runs; every list ends within its steps' watchdog time.
static void wait_idle(void) {
    for (;;) {
        cli();
        if (!running) {
            sei();
            return;
        }
        sleep_enable();
        sei();
        sleep_cpu();
        sleep_disable();
    }
}

void twi_run(const twi_list* list) {
    while (!twi_start(list)) {
        wait_idle();
    }
    wait_idle();
}

twi_result twi_write_register(uint8_t address, uint8_t reg, uint8_t value) {
    const twi_step steps[] = {{TWI_STEP_START, (uint8_t)(address << 1)},
                              {TWI_STEP_SEND, reg},
                              {TWI_STEP_SEND, value},
                              {TWI_STEP_STOP, 0},
                              {TWI_STEP_END, 0}};
    twi_result r = TWI_OK;
    const twi_list list = {steps, NULL, &r};
    twi_run(&list);
    return r;
}

twi_result twi_read_registers(uint8_t address, uint8_t reg, uint8_t* out, uint8_t n) {
    const twi_step steps[] = {{TWI_STEP_START, (uint8_t)(address << 1)},
                              {TWI_STEP_SEND, reg},
                              {TWI_STEP_START, (uint8_t)(address << 1 | 1)}, // repeated start
                              {TWI_STEP_RECEIVE, n},
                              {TWI_STEP_STOP, 0},
                              {TWI_STEP_END, 0}};
    twi_result r = TWI_OK;
    const twi_list list = {steps, out, &r};
    twi_run(&list);
    return r;
}

const char* twi_result_text(twi_result r) {
    switch (r) {
    case TWI_OK:
        return "ok";
    case TWI_NACK_ADDRESS:
        return "no ACK";
    case TWI_NACK_DATA:
        return "data NACK";
    case TWI_TIMEOUT:
        return "timeout";
    default:
        return "bus error";
    }
}
