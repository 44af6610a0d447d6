/* ticks.c - TIMER0 as the tick source: 32-bit, 16 MHz (prescaler 0).
 *
 * The nRF51 has no SysTick and no cycle counter. On a board the TIMER counts
 * the 16 MHz crystal, one tick per CPU clock. Under QEMU it counts virtual
 * time, and with -icount shift=0 (1 instruction = 1 ns) one tick is 62.5
 * instructions: emulated time, not cycles of a real chip.
 *
 * Each read captures the counter and clears it (board.h says why); the 64-bit
 * count is the sum of the captures. A gap of over 2^32 ticks (268 s) between
 * two reads would lose whole wraps: the protocol reads the counter at every
 * row, and only idle time between requests is ever that long. */
#include "nrf51.h"
#include "../common/board.h"

const char board_tick_unit[] = "nrf51-timer0-16MHz";

static uint64_t total;

void ticks_init(void);

void ticks_init(void)
{
    TIMER0_MODE = 0;        /* timer, not counter */
    TIMER0_BITMODE = 3;     /* 32 bit */
    TIMER0_PRESCALER = 0;   /* 16 MHz */
    TIMER0_TASKS_CLEAR = 1;
    TIMER0_TASKS_START = 1;
}

uint64_t board_ticks(void)
{
    uint32_t v;
    TIMER0_TASKS_CAPTURE0 = 1;
    v = TIMER0_CC0;
    TIMER0_TASKS_CLEAR = 1;
    total += v;
    return total;
}
