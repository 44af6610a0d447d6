/* ticks.c - SysTick on the core clock as the tick source, for the boards
 * that have one (the MPS2 images, the RP2040); the board names the unit
 * (board_tick_unit, e.g. "systick-25MHz") and links this file.
 *
 * On a board a tick is one core clock cycle. Under an emulator SysTick counts
 * its virtual time: emulated time, not cycles of a real chip.
 *
 * Each read takes the ticks since the previous read and restarts the counter
 * (board.h says why). SysTick is a 24-bit down-counter; its interrupt counts
 * the periods completed between two reads. */
#include "../scs.h"
#include "../../common/board.h"

#define RELOAD 0x00FFFFFFu
#define PERIOD ((uint64_t)RELOAD + 1u)

static volatile uint64_t periods;   /* ticks in periods completed since the restart */
static uint64_t total;

void systick_irq(void);
void ticks_init(void);

void systick_irq(void)
{
    periods += PERIOD;
}

void ticks_init(void)
{
    SYST_RVR = RELOAD;
    SYST_CVR = 0;
    SYST_CSR = SYST_CSR_CPUCLK | SYST_CSR_TICKINT | SYST_CSR_ENABLE;
}

uint64_t board_ticks(void)
{
    uint64_t p;
    uint32_t v;
    __asm__ volatile("cpsid i" ::: "memory");
    /* After a write the counter reads 0 until the next clock, then RELOAD,
     * and counts down to 0 again RELOAD + 1 ticks after the write, when the
     * interrupt pends. With interrupts masked a pending SysTick means one
     * more period; re-reading after seeing it gives a value from the new one. */
    p = periods;
    v = SYST_CVR;
    if (SCB_ICSR & SCB_ICSR_PENDSTSET) {
        p += PERIOD;
        v = SYST_CVR;
    }
    SYST_CVR = 0;                       /* restart: the next interval starts here */
    SCB_ICSR = SCB_ICSR_PENDSTCLR;
    periods = 0;
    total += p + (v ? RELOAD - v + 1u : 0u);
    __asm__ volatile("cpsie i" ::: "memory");
    return total;
}
