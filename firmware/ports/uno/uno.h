/* uno.h - what the ATmega328P drivers give main.c: a USART with an
 * interrupt-fed receive ring, and Timer1 as a cycle counter. Nothing here
 * knows about frames or pixels. */
#ifndef UNO_H
#define UNO_H
#include <stdint.h>
#include <stddef.h>
#include <stdbool.h>

/* USART0 8N1 at UNO_BAUD (uart.c), receive interrupt on. */
void uno_uart_init(void);

/* Next received byte; sleeps (idle mode) until the receive interrupt has
 * put one in the ring. */
uint8_t uno_uart_getc(void);

/* The next received byte, or -1 when the ring is empty: never waits. */
int uno_uart_poll(void);

/* Queues n bytes for the transmit interrupt, waiting only while the ring is
 * full; never drops a byte. */
void uno_uart_write(const uint8_t *p, size_t n);

/* Timer1 counting CPU clocks (ticks.c). */
void uno_ticks_init(void);

/* Cycles since the previous call, accumulated into a 64-bit count. */
uint64_t uno_ticks(void);

#endif
