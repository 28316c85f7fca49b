// USART0 driver: interrupt-driven transmit ring (whole lines or nothing) and receive ring.
#pragma once

#include <stdbool.h>
#include <stdint.h>

// Transmit ring size: holds a banner and several data lines, so replies never block a poll.
#define UART_TX_SIZE 608
// Receive ring: the host sends its startup commands and ID at once (AcquisitionSession), e.g.
// "FRESH ON", "PROTO 2", "ODR GYRO 800", "ODR MAG 75", "RATE MAG 150", "RATE 800", "ID": 66
// bytes, more than the 64 it had.
#define UART_RX_SIZE 96

// Sets 8N1 at baud (double speed mode: exact for 250000, 500000 and 1000000 at 16 MHz) and
// enables the receiver, the transmitter and their interrupts.
void uart_init(uint32_t baud);
// The baud rate the EEPROM selects (byte 0: 1 = 115200, 2 = 250000, 3 = 500000, 4 = 1000000),
// else DEFAULT_BAUD.
uint32_t uart_baud_from_eeprom(void);
// Bytes free in the transmit ring.
uint16_t uart_tx_free(void);
// Queues all n bytes if they fit; returns false (and queues nothing) otherwise.
bool uart_try_write(const char* data, uint16_t n);
// Queues n bytes, waiting for room (boot messages only: it stalls the main loop).
void uart_write_blocking(const char* data, uint16_t n);
// Takes one received byte; returns -1 when there is none.
int16_t uart_read(void);
// True when received bytes are waiting.
bool uart_rx_pending(void);
