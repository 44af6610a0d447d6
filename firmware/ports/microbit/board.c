/* board.c - BBC micro:bit v1 (nRF51822, Cortex-M0 at 16 MHz, 16 KB RAM). */
#include "nrf51.h"
#include "../common/board.h"

const char board_name[] = "microbit";

void uart_init(void);
void ticks_init(void);

void board_init(void)
{
    /* bounded wait: the crystal starts in well under a millisecond on a board */
    uint32_t spin = 100000;
    CLOCK_EVENTS_HFCLKSTARTED = 0;
    CLOCK_TASKS_HFCLKSTART = 1;
    while (!CLOCK_EVENTS_HFCLKSTARTED && --spin) {}
    ticks_init();
    uart_init();
    __asm__ volatile("cpsie i" ::: "memory");
}
