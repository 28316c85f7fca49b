#include "uart.h"

#include "config.h"

#include <avr/eeprom.h>
#include <avr/interrupt.h>
#include <avr/io.h>
#include <string.h>
#include <util/atomic.h>

static volatile char tx_ring[UART_TX_SIZE];
static volatile uint16_t tx_head; // written by the main loop
static volatile uint16_t tx_tail; // written by the UDRE interrupt
static volatile char rx_ring[UART_RX_SIZE];
static volatile uint8_t rx_head; // written by the RX interrupt
static volatile uint8_t rx_tail; // written by the main loop

void uart_init(uint32_t baud) {
    // U2X: UBRR = F_CPU / (8 baud) - 1, rounded (115200 -> 16, i.e. 117647 baud, +2.1 %).
    // U2X first: simavr (the emulated board) derives its byte time when UBRR0L is written.
    const uint16_t ubrr = (uint16_t)((F_CPU + 4UL * baud) / (8UL * baud) - 1UL);
    UCSR0A = _BV(U2X0);
    UBRR0H = (uint8_t)(ubrr >> 8);
    UBRR0L = (uint8_t)ubrr;
    UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
    UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
}

uint32_t uart_baud_from_eeprom(void) {
    switch (eeprom_read_byte((const uint8_t*)0)) {
    case 1:
        return 115200UL;
    case 2:
        return 250000UL;
    case 3:
        return 500000UL;
    case 4:
        return 1000000UL;
    default:
        return DEFAULT_BAUD;
    }
}

uint16_t uart_tx_free(void) {
    uint16_t head, tail;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
        head = tx_head;
        tail = tx_tail;
    }
    const uint16_t used = head >= tail ? head - tail : UART_TX_SIZE - tail + head;
    return UART_TX_SIZE - 1 - used;
}

bool uart_try_write(const char* data, uint16_t n) {
    if (uart_tx_free() < n) {
        return false;
    }
    // Copied in at most two pieces (to the ring's end, then from its start). Hazard: the UDRE
    // interrupt reads only between tail and head, so the bytes beyond head are ours until head
    // moves; volatile is cast away for memcpy, and the atomic block below orders the stores.
    const uint16_t head = tx_head;
    const uint16_t first = n < UART_TX_SIZE - head ? n : UART_TX_SIZE - head;
    memcpy((char*)tx_ring + head, data, first);
    memcpy((char*)tx_ring, data + first, n - first);
    const uint16_t end = head + n;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
        tx_head = end >= UART_TX_SIZE ? end - UART_TX_SIZE : end;
    }
    UCSR0B |= _BV(UDRIE0);
    return true;
}

void uart_write_blocking(const char* data, uint16_t n) {
    while (n > 0) {
        const uint16_t chunk = n < 64 ? n : 64;
        while (!uart_try_write(data, chunk)) {
        }
        data += chunk;
        n -= chunk;
    }
}

int16_t uart_read(void) {
    if (rx_head == rx_tail) {
        return -1;
    }
    const uint8_t c = (uint8_t)rx_ring[rx_tail];
    rx_tail = (uint8_t)((rx_tail + 1) % UART_RX_SIZE);
    return c;
}

bool uart_rx_pending(void) {
    return rx_head != rx_tail;
}

ISR(USART_UDRE_vect) {
    const uint16_t tail = tx_tail;
    if (tail == tx_head) {
        UCSR0B &= (uint8_t)~_BV(UDRIE0);
        return;
    }
    UDR0 = (uint8_t)tx_ring[tail];
    tx_tail = tail + 1 == UART_TX_SIZE ? 0 : tail + 1;
}

ISR(USART_RX_vect) {
    const uint8_t c = UDR0;
    const uint8_t next = (uint8_t)((rx_head + 1) % UART_RX_SIZE);
    if (next != rx_tail) { // a full ring drops the byte; the command it belongs to gets ERR
        rx_ring[rx_head] = (char)c;
        rx_head = next;
    }
}
