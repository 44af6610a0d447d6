/* tx_ring.h - the transmit side of a board's UART: bytes queued by the main
 * loop, sent by the UART's transmit interrupt, so a LINE frame leaves while the
 * next row renders instead of holding the renderer until its last byte is out.
 * The main loop writes head, the ISR (or the main loop with interrupts masked,
 * to start an idle transmitter) takes from tail; indices only grow (mod 2^32),
 * as in rx_ring.h.
 *
 *     tx_ring_write(p, n): queue n bytes, waiting while the ring is full
 *
 * A board defines tx_ring_start(), called with interrupts masked when bytes
 * were queued and its transmitter is idle (board_tx_idle), which hands the UART
 * the first byte; its ISR then hands it tx_ring_next() until the ring is empty
 * and sets board_tx_idle again. */
#ifndef TX_RING_H
#define TX_RING_H
#include <stdint.h>
#include <stdbool.h>
#include <stddef.h>
#include "irq.h"   /* from the arch folder */

#ifndef TX_RING_SIZE
#define TX_RING_SIZE 256u   /* power of two */
#endif

typedef struct {
    volatile uint32_t head;   /* written by the main loop */
    volatile uint32_t tail;   /* written by whoever feeds the UART */
    volatile bool idle;       /* the UART has nothing to send and no interrupt to come */
    uint8_t buf[TX_RING_SIZE];
} tx_ring;

extern tx_ring board_tx;

/* The board's: give the idle UART the first queued byte (interrupts masked). */
void tx_ring_start(void);

static inline bool tx_ring_empty(const tx_ring *r) { return r->head == r->tail; }

/* ISR side (or tx_ring_start): the caller checked tx_ring_empty first. */
static inline uint8_t tx_ring_next(tx_ring *r)
{
    uint8_t b = r->buf[r->tail % TX_RING_SIZE];
    __asm__ volatile("" ::: "memory");   /* byte read before the slot is freed */
    r->tail = r->tail + 1u;
    return b;
}

static inline void tx_ring_write(const uint8_t *p, size_t n)
{
    tx_ring *r = &board_tx;
    while (n--) {
        while (r->head - r->tail >= TX_RING_SIZE) {}   /* full: the ISR frees a slot */
        r->buf[r->head % TX_RING_SIZE] = *p++;
        __asm__ volatile("" ::: "memory");   /* byte stored before head moves */
        r->head = r->head + 1u;
        if (r->idle) {
            irq_disable();
            if (r->idle) {
                r->idle = false;
                tx_ring_start();
            }
            irq_enable();
        }
    }
}

#endif
