#include "twi.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/twi.h>

// One byte at 400 kHz is 22.5 us (360 cycles); a loop turn is about 8 cycles, so this allows
// about 1 ms per step before giving up.
#define TWI_SPIN_LIMIT 2000U

// Each step ends in the TWI interrupt, which only records it: waiting on this flag rather than
// on TWCR's TWINT bit also works on simavr 1.6, whose TWINT reads 1 right after being cleared
// (the emulated board of the tests); the interrupt comes at the right time on both.
static volatile uint8_t step_done;

ISR(TWI_vect) {
    step_done = 1;
    TWCR = _BV(TWEN); // no further interrupt; TWINT written 0 leaves the bus as it is
}

// Starts the next bus step: TWINT cleared, the interrupt on, and the given bits.
static void go(uint8_t bits) {
    step_done = 0;
    TWCR = (uint8_t)(_BV(TWINT) | _BV(TWEN) | _BV(TWIE) | bits);
}

void twi_init(void) {
    PORTC |= _BV(PC4) | _BV(PC5);
    TWSR = 0;                                          // prescaler 1
    TWBR = (uint8_t)((F_CPU / 400000UL - 16UL) / 2UL); // 12
    TWCR = _BV(TWEN);
}

static twi_result wait_int(void) {
    for (uint16_t n = TWI_SPIN_LIMIT; n > 0; --n) {
        if (step_done) {
            return TWI_OK;
        }
    }
    return TWI_TIMEOUT;
}

static void stop(void) {
    TWCR = _BV(TWINT) | _BV(TWEN) | _BV(TWSTO);
    for (uint16_t n = TWI_SPIN_LIMIT; n > 0 && (TWCR & _BV(TWSTO)); --n) {
    }
}

// After a timeout the peripheral may be mid-transfer: switching it off and on frees it.
static twi_result fail(twi_result r) {
    if (r == TWI_TIMEOUT) {
        TWCR = 0;
        TWCR = _BV(TWEN);
    } else {
        stop();
    }
    return r;
}

static twi_result start(uint8_t sla) {
    go(_BV(TWSTA));
    if (wait_int() != TWI_OK) {
        return TWI_TIMEOUT;
    }
    const uint8_t s = TW_STATUS;
    if (s != TW_START && s != TW_REP_START) {
        return TWI_BUS_ERROR;
    }
    TWDR = sla;
    go(0);
    if (wait_int() != TWI_OK) {
        return TWI_TIMEOUT;
    }
    const uint8_t a = TW_STATUS;
    // TW_MT_DATA_ACK after SLA+W is not what the datasheet says, but simavr 1.6 (the emulated
    // board of the tests) reports it, and Arduino's Wire library accepts it too.
    if (a == TW_MT_SLA_ACK || a == TW_MR_SLA_ACK || a == TW_MT_DATA_ACK) {
        return TWI_OK;
    }
    if (a == TW_MT_SLA_NACK || a == TW_MR_SLA_NACK || a == TW_MT_DATA_NACK) { // as above
        return TWI_NACK_ADDRESS;
    }
    return TWI_BUS_ERROR;
}

static twi_result send(uint8_t byte) {
    TWDR = byte;
    go(0);
    if (wait_int() != TWI_OK) {
        return TWI_TIMEOUT;
    }
    return TW_STATUS == TW_MT_DATA_ACK ? TWI_OK : TWI_NACK_DATA;
}

static twi_result receive(uint8_t* out, uint8_t n) {
    for (uint8_t i = 0; i < n; ++i) {
        const uint8_t last = i + 1 == n;
        go(last ? 0 : _BV(TWEA));
        if (wait_int() != TWI_OK) {
            return TWI_TIMEOUT;
        }
        if (TW_STATUS != (last ? TW_MR_DATA_NACK : TW_MR_DATA_ACK)) {
            return TWI_BUS_ERROR;
        }
        out[i] = TWDR;
    }
    return TWI_OK;
}

twi_result twi_write_register(uint8_t address, uint8_t reg, uint8_t value) {
    twi_result r = start((uint8_t)(address << 1));
    if (r == TWI_OK) {
        r = send(reg);
    }
    if (r == TWI_OK) {
        r = send(value);
    }
    if (r != TWI_OK) {
        return fail(r);
    }
    stop();
    return TWI_OK;
}

twi_result twi_read_registers(uint8_t address, uint8_t reg, uint8_t* out, uint8_t n) {
    twi_result r = start((uint8_t)(address << 1));
    if (r == TWI_OK) {
        r = send(reg);
    }
    if (r == TWI_OK) { // repeated start, then read
        r = start((uint8_t)((address << 1) | 1));
    }
    if (r == TWI_OK) {
        r = receive(out, n);
    }
    if (r != TWI_OK) {
        return fail(r);
    }
    stop();
    return TWI_OK;
}

twi_result twi_read_current(uint8_t address, uint8_t* out, uint8_t n) {
    twi_result r = start((uint8_t)((address << 1) | 1));
    if (r == TWI_OK) {
        r = receive(out, n);
    }
    if (r != TWI_OK) {
        return fail(r);
    }
    stop();
    return TWI_OK;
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
