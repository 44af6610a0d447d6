/* rx_ring.h - single-producer (UART ISR) / single-consumer (main loop) byte
 * ring. The UART has a receive register of one byte (a few on the nRF51), so
 * the ISR must empty it before the next byte arrives; the ring absorbs a
 * frame's worth while the main loop is busy. Indices only grow (mod 2^32) and
 * each side writes only its own, so no lock is needed on a single core. */
#ifndef RX_RING_H
#define RX_RING_H
#include <stdint.h>
#include <stdbool.h>

#ifndef RX_RING_SIZE
#define RX_RING_SIZE 64u   /* power of two */
#endif

typedef struct {
    volatile uint32_t head;   /* written by the ISR */
    volatile uint32_t tail;   /* written by the main loop */
    uint8_t buf[RX_RING_SIZE];
} rx_ring;

extern rx_ring board_rx;

static inline bool rx_ring_full(const rx_ring *r)
{
    return r->head - r->tail >= RX_RING_SIZE;
}

static inline bool rx_ring_empty(const rx_ring *r) { return r->head == r->tail; }

/* ISR side: the caller checked rx_ring_full first. */
static inline void rx_ring_put(rx_ring *r, uint8_t b)
{
    r->buf[r->head % RX_RING_SIZE] = b;
    __asm__ volatile("" ::: "memory");   /* byte stored before head moves */
    r->head = r->head + 1u;
}

/* Main-loop side: the caller checked rx_ring_empty first. */
static inline uint8_t rx_ring_get(rx_ring *r)
{
    uint8_t b = r->buf[r->tail % RX_RING_SIZE];
    __asm__ volatile("" ::: "memory");   /* byte read before the slot is freed */
    r->tail = r->tail + 1u;
    return b;
}

#endif
