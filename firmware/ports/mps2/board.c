/* board.c - Arm MPS2 with the AN385 (Cortex-M3) or AN386 (Cortex-M4) FPGA
 * image; the two share the CMSDK peripherals, so one port serves both and
 * only the name differs (-DMPS2_BOARD_NAME="mps2-an386"). */
#include "cmsdk.h"
#include "../common/board.h"

#ifndef MPS2_BOARD_NAME
#define MPS2_BOARD_NAME "mps2-an385"
#endif

const char board_name[] = MPS2_BOARD_NAME;
const char board_tick_unit[] = "systick-25MHz";   /* cortex-m/systick/ticks.c */

void uart_init(void);
void ticks_init(void);

void board_init(void)
{
    ticks_init();
    uart_init();
    __asm__ volatile("cpsie i" ::: "memory");
}
