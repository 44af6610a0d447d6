/* ticks.c - SysTick on the 25 MHz core clock as the tick source.
 *
 * On an MPS2 FPGA board a tick is one core clock cycle. Under QEMU SysTick
 * counts virtual time, and with -icount shift=0 (1 instruction = 1 ns) one
 * tick is 40 instructions: emulated time, not cycles of a real chip.
 *
 * SysTick is a 24-bit down-counter (0.67 s at 25 MHz); its interrupt counts
 * the wraps and board_ticks combines the two. */
#include "cmsdk.h"
#include "../cortex-m/board.h"

const char board_tick_unit[] = "systick-25MHz";

#define RELOAD 0x00FFFFFFu

static volatile uint64_t wrapped;   /* ticks in completed SysTick periods */

void systick_irq(void);
void ticks_init(void);

void systick_irq(void)
{
    wrapped += (uint64_t)RELOAD + 1u;
}

void ticks_init(void)
{
    SYST_RVR = RELOAD;
    SYST_CVR = 0;
    SYST_CSR = SYST_CSR_CPUCLK | SYST_CSR_TICKINT | SYST_CSR_ENABLE;
}

uint64_t board_ticks(void)
{
    uint64_t w;
    uint32_t v;
    /* with interrupts masked a wrap shows as a pending SysTick; whether it
     * came before or after the first read, re-reading after it is seen gives
     * a value from the new period */
    __asm__ volatile("cpsid i" ::: "memory");
    w = wrapped;
    v = SYST_CVR;
    if (SCB_ICSR & SCB_ICSR_PENDSTSET) {
        w += (uint64_t)RELOAD + 1u;
        v = SYST_CVR;
    }
    __asm__ volatile("cpsie i" ::: "memory");
    return w + (RELOAD - v);
}

void board_ticks_rephase(void)
{
    uint64_t t = board_ticks();
    uint32_t v;
    __asm__ volatile("cpsid i" ::: "memory");
    /* a write clears the counter; it reloads on the next clock edge, so the
     * new period starts exactly here whatever the old phase was */
    SYST_CVR = 0;
    do {
        v = SYST_CVR;
    } while (v == 0);
    SCB_ICSR = SCB_ICSR_PENDSTCLR;   /* the restart is not a wrap */
    wrapped = t - (RELOAD - v);      /* so the count resumes at t */
    __asm__ volatile("cpsie i" ::: "memory");
}
