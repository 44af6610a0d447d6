/* board.h - what a Cortex-M board folder provides to the shared main.c.
 *
 * A board is a UART (interrupt-driven receive into rx_ring; transmit from
 * tx_ring by interrupt, or blocking), a free-running tick source, and a name. main.c turns these into
 * the fr_port the protocol loop wants; nothing here knows about frames. */
#ifndef BOARD_H
#define BOARD_H
#include <stdint.h>
#include <stddef.h>

extern const char board_name[];      /* announced in HELLO, e.g. "microbit" */
extern const char board_tick_unit[]; /* what one tick counts, in HELLO and DONE */

/* Clocks, UART and tick source; interrupts are enabled when it returns. */
void board_init(void);

/* Sends n bytes; never drops a byte. The micro:bit and the MPS2 queue them
 * for their transmit interrupt (tx_ring.h) and wait only while the ring is
 * full; the other boards wait for the transmitter. */
void board_uart_write(const uint8_t *p, size_t n);

/* Re-arms the receive interrupt after main.c made room in rx_ring (the ISR
 * disables it when the ring is full, so the UART holds off the sender). */
void board_uart_rx_resume(void);

/* 64-bit tick count: the whole ticks of the hardware counter, which each
 * read restarts. Restarting drops the fraction of a tick in progress (the
 * count runs slow by under one tick per read), and in exchange an interval
 * between two reads is the same number of ticks whatever the counter's phase
 * was when it began: under QEMU -icount a function of the instructions run,
 * not of when the host's bytes happened to arrive. */
uint64_t board_ticks(void);


#endif
