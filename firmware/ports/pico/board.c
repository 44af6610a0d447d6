/* board.c - Raspberry Pi Pico (RP2040: two Cortex-M0+ at 125 MHz, 264 KB
 * SRAM; this port runs on core 0 only). Clocks as the Pico's SDK sets them up:
 * the 12 MHz crystal as clk_ref, the system PLL at 125 MHz as clk_sys and
 * clk_peri, which the UART divides. */
#include "rp2040.h"
#include "../common/board.h"

const char board_name[] = "pico";
const char board_tick_unit[] = "systick-125MHz";   /* cortex-m/systick/ticks.c */

void uart_init(void);
void ticks_init(void);

/* Takes blocks out of reset and waits until they are. Bounded, as every wait
 * here: a hung block leaves the UART silent, which the host reports. */
static void unreset(uint32_t blocks)
{
    uint32_t spin = 100000;
    RP_CLR(RESETS_RESET) = blocks;
    while ((RESETS_DONE & blocks) != blocks && --spin) {}
}

static void clocks_init(void)
{
    uint32_t spin = 100000;
    XOSC_CTRL = XOSC_CTRL_1_15MHZ;
    XOSC_STARTUP = (XOSC_HZ / 1000u + 128u) / 256u;   /* ~1 ms, in units of 256 cycles */
    RP_SET(0x40024000u) = XOSC_CTRL_ENABLE;
    while (!(XOSC_STATUS & XOSC_STABLE) && --spin) {}
    CLK_REF_CTRL = CLK_REF_SRC_XOSC;
    for (spin = 100000; !(CLK_REF_SELECTED & (1u << CLK_REF_SRC_XOSC)) && --spin;) {}
    CLK_SYS_CTRL = 0;   /* clk_ref while the PLL starts */
    for (spin = 100000; !(CLK_SYS_SELECTED & 1u) && --spin;) {}

    unreset(RESET_PLL_SYS);
    PLL_SYS_CS = 1u;        /* reference divider 1 */
    PLL_SYS_FBDIV = 125u;
    RP_CLR(0x40028004u) = PLL_PWR_PD | PLL_PWR_VCOPD;
    for (spin = 100000; !(PLL_SYS_CS & PLL_CS_LOCK) && --spin;) {}
    PLL_SYS_PRIM = (6u << 16) | (2u << 12);
    RP_CLR(0x40028004u) = PLL_PWR_POSTDIVPD;

    CLK_SYS_CTRL = CLK_SYS_SRC_AUX;   /* aux source 0: pll_sys */
    for (spin = 100000; !(CLK_SYS_SELECTED & (1u << CLK_SYS_SRC_AUX)) && --spin;) {}
    CLK_PERI_CTRL = CLK_PERI_ENABLE;
}

void board_init(void)
{
    clocks_init();
    unreset(RESET_IO_BANK0 | RESET_PADS_BANK0 | RESET_UART0);
    ticks_init();
    uart_init();
    __asm__ volatile("cpsie i" ::: "memory");
}
