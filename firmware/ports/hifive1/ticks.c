/* ticks.c - minstret, the hart's 64-bit count of instructions retired, as the
 * tick source: on the FE310 and under QEMU's -icount alike it counts
 * instructions, not cycles (the FE310's mcycle would count cycles; QEMU has no
 * model of the FE310's pipeline to make those meaningful). On RV32 the count
 * is two CSRs; reading high, low, high again rules out a carry between them. */
#include <stdint.h>
#include "../common/board.h"

const char board_tick_unit[] = "rv32-minstret";

uint64_t board_ticks(void)
{
    uint32_t hi, lo, hi2;
    do {
        __asm__ volatile("csrr %0, minstreth" : "=r"(hi));
        __asm__ volatile("csrr %0, minstret" : "=r"(lo));
        __asm__ volatile("csrr %0, minstreth" : "=r"(hi2));
    } while (hi != hi2);
    return ((uint64_t)hi << 32) | lo;
}
