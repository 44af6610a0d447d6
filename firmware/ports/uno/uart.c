/* uart.c - USART0 (the Uno's USB-serial bridge on pins 0/1), 8N1.
 *
 * Receive is interrupt-driven into a small ring, because the main loop is
 * busy for milliseconds at a time (decoding a frame, preparing a scene) and
 * the USART holds only two bytes. The host sends a frame and waits for the
 * answer, so the ring needs to absorb only the bytes that arrive while one
 * frame is handled, or while one row renders: the device polls the ring
 * between lines (uno_uart_poll), and the host sends one CREDIT (11 bytes on
 * the wire) per 4 lines at most. When it is full the receive interrupt is
 * switched off and the USART holds two more bytes; a real Uno's bridge has
 * no flow control, so beyond that bytes would be lost (and the frame asked
 * for again), while under simavr the input FIFO signals XOFF and the harness
 * stops sending.
 *
 * Transmit goes through a ring too, emptied by the data-register-empty
 * interrupt: the device returns to rendering the next row as soon as the
 * previous LINE frame is in the ring, and the frame leaves while the row
 * renders (at 115200 baud a byte takes 1360 cycles, a 64-pixel RGB888 line
 * about a third of a row's render). The ring is smaller than a frame (2 KB
 * of RAM): write waits only for what does not fit. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "uno.h"

#ifndef F_CPU
#error "F_CPU (the board clock, Hz) must be set by the build"
#endif
#ifndef UNO_BAUD
#define UNO_BAUD 115200UL
#endif

/* Double-speed mode (U2X): baud = F_CPU / (8 (UBRR + 1)), rounded to the
 * nearest divisor. At 16 MHz 115200 is 117647 (+2.1%), exactly what the
 * Uno's ATmega16U2 bridge produces with the same divisor, so the two ends
 * agree; 250000, 500000 and 1000000 are exact. */
#define UNO_UBRR ((F_CPU + 4UL * UNO_BAUD) / (8UL * UNO_BAUD) - 1UL)
#define UNO_BAUD_REAL (F_CPU / (8UL * (UNO_UBRR + 1UL)))
#if UNO_UBRR > 4095
#error "UNO_BAUD too low for F_CPU"
#endif
#if (UNO_BAUD_REAL * 1000UL / UNO_BAUD) > 1025UL || (UNO_BAUD_REAL * 1000UL / UNO_BAUD) < 975UL
#error "UNO_BAUD cannot be reached within 2.5% from F_CPU"
#endif

/* Powers of two up to 128; 8-bit indices, so each side's update is one store. */
#define RX_RING_SIZE 16u
#ifndef UNO_TX_RING
#define UNO_TX_RING 128u
#endif
#if UNO_TX_RING & (UNO_TX_RING - 1) || UNO_TX_RING > 128
#error "UNO_TX_RING must be a power of two, at most 128"
#endif

static uint8_t rx_ring[RX_RING_SIZE];
static volatile uint8_t rx_head;   /* written by the ISR */
static volatile uint8_t rx_tail;   /* written by the main loop */
static uint8_t tx_ring[UNO_TX_RING];
static volatile uint8_t tx_head;   /* written by the main loop */
static volatile uint8_t tx_tail;   /* written by the ISR */

void uno_uart_init(void)
{
    UBRR0H = (uint8_t)(UNO_UBRR >> 8);
    UBRR0L = (uint8_t)UNO_UBRR;
    UCSR0A = _BV(U2X0);
    UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);               /* 8N1 */
    UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
}

ISR(USART_RX_vect)
{
    uint8_t head = rx_head;
    rx_ring[head % RX_RING_SIZE] = UDR0;
    rx_head = (uint8_t)(head + 1u);
    /* full: leave the next bytes in the USART until the main loop reads one */
    if ((uint8_t)(rx_head - rx_tail) >= RX_RING_SIZE) UCSR0B &= (uint8_t)~_BV(RXCIE0);
}

int uno_uart_poll(void)
{
    uint8_t b;
    uint8_t sreg = SREG;
    cli();
    if (rx_head == rx_tail) {
        SREG = sreg;
        return -1;
    }
    b = rx_ring[rx_tail % RX_RING_SIZE];
    rx_tail = (uint8_t)(rx_tail + 1u);
    UCSR0B |= _BV(RXCIE0);        /* there is room again */
    SREG = sreg;
    return b;
}

uint8_t uno_uart_getc(void)
{
    uint8_t b;
    /* Test and sleep with interrupts off: SEI enables them only after the
     * next instruction, so a byte arriving between the test and SLEEP still
     * wakes the CPU instead of being slept through. */
    set_sleep_mode(SLEEP_MODE_IDLE);
    cli();
    while (rx_head == rx_tail) {
        sleep_enable();
        sei();
        sleep_cpu();
        sleep_disable();
        cli();
    }
    b = rx_ring[rx_tail % RX_RING_SIZE];
    rx_tail = (uint8_t)(rx_tail + 1u);
    UCSR0B |= _BV(RXCIE0);        /* there is room again; still under cli */
    sei();
    return b;
}

/* The next byte out; off when the ring is empty, so it does not fire again
 * until write has put a byte in. */
ISR(USART_UDRE_vect)
{
    uint8_t tail = tx_tail;
    UDR0 = tx_ring[tail % UNO_TX_RING];
    tx_tail = ++tail;
    if (tail == tx_head) UCSR0B &= (uint8_t)~_BV(UDRIE0);
}

void uno_uart_write(const uint8_t *p, size_t n)
{
    while (n--) {
        uint8_t head = tx_head, sreg;
        while ((uint8_t)(head - tx_tail) >= UNO_TX_RING) {}   /* full: the ISR frees a slot */
        tx_ring[head % UNO_TX_RING] = *p++;
        tx_head = (uint8_t)(head + 1u);
        /* UCSR0B is outside the bit-addressable I/O space: its read-modify-write
         * must not interleave with the receive ISR's */
        sreg = SREG;
        cli();
        UCSR0B |= _BV(UDRIE0);
        SREG = sreg;
    }
}
