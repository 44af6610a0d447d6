/* board.c - SiFive HiFive1 Rev B (FE310-G002: RV32IMAC, 16 KB data RAM). */
#include "fe310.h"
#include "../common/board.h"

const char board_name[] = "hifive1";

void uart_init(void);

void board_init(void)
{
    uart_init();
    /* UART0 through the PLIC to the hart's machine external interrupt */
    PLIC_PRIORITY(UART0_IRQ) = 1u;
    PLIC_THRESHOLD = 0u;
    PLIC_ENABLE0 = 1u << UART0_IRQ;
    __asm__ volatile("csrs mie, %0" :: "r"(1u << 11) : "memory");   /* MEIE */
    __asm__ volatile("csrs mstatus, 8" ::: "memory");               /* MIE */
}
