/* ticks.c - TIMER0 as the tick source: 32-bit, 16 MHz (prescaler 0).
 *
 * The nRF51 has no SysTick and no cycle counter. On a board the TIMER counts
 * the 16 MHz crystal, one tick per CPU clock. Under QEMU it counts virtual
 * time, and with -icount shift=0 (1 instruction = 1 ns) one tick is 62.5
 * instructions: emulated time, not cycles of a real chip.
 *
 * The 32-bit counter is extended to 64 bits by noticing wraps when it is
 * read: the protocol reads it at least once per rendered row, far more often
 * than the 268 s a wrap takes. */
#include "nrf51.h"
#include "../cortex-m/board.h"

const char board_tick_unit[] = "nrf51-timer0-16MHz";

static uint64_t base;     /* ticks before the counter's current run */
static uint32_t last;     /* last value read, to notice a wrap */

void ticks_init(void);

void ticks_init(void)
{
    TIMER0_MODE = 0;        /* timer, not counter */
    TIMER0_BITMODE = 3;     /* 32 bit */
    TIMER0_PRESCALER = 0;   /* 16 MHz */
    TIMER0_TASKS_CLEAR = 1;
    TIMER0_TASKS_START = 1;
}

static uint32_t read_counter(void)
{
    TIMER0_TASKS_CAPTURE0 = 1;
    return TIMER0_CC0;
}

uint64_t board_ticks(void)
{
    uint32_t now = read_counter();
    if (now < last) base += (uint64_t)1 << 32;
    last = now;
    return base + now;
}

void board_ticks_rephase(void)
{
    uint64_t t = board_ticks();
    TIMER0_TASKS_CLEAR = 1;
    base = t;
    last = 0;
}
