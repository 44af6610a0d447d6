/* rp2040.h - the few RP2040 registers this port uses (RP2040 datasheet:
 * resets, XOSC, PLL, clocks, IO bank 0, the PL011 UART). Each block has
 * atomic set and clear aliases at +0x2000 and +0x3000. */
#ifndef RP2040_H
#define RP2040_H
#include <stdint.h>
#include "../cortex-m/scs.h"

#define RP_REG(addr) (*(volatile uint32_t *)(addr))
#define RP_SET(addr) RP_REG((addr) + 0x2000u)
#define RP_CLR(addr) RP_REG((addr) + 0x3000u)

/* resets */
#define RESETS_RESET      0x4000C000u
#define RESETS_DONE       RP_REG(0x4000C008u)
#define RESET_IO_BANK0    (1u << 5)
#define RESET_PADS_BANK0  (1u << 8)
#define RESET_PLL_SYS     (1u << 12)
#define RESET_UART0       (1u << 22)

/* crystal oscillator: 12 MHz on the Pico */
#define XOSC_HZ           12000000u
#define XOSC_CTRL         RP_REG(0x40024000u)
#define XOSC_STATUS       RP_REG(0x40024004u)
#define XOSC_STARTUP      RP_REG(0x4002400Cu)
#define XOSC_CTRL_1_15MHZ 0xAA0u
#define XOSC_CTRL_ENABLE  (0xFABu << 12)
#define XOSC_STABLE       (1u << 31)

/* system PLL */
#define PLL_SYS_CS        RP_REG(0x40028000u)
#define PLL_SYS_PWR       RP_REG(0x40028004u)
#define PLL_SYS_FBDIV     RP_REG(0x40028008u)
#define PLL_SYS_PRIM      RP_REG(0x4002800Cu)
#define PLL_CS_LOCK       (1u << 31)
#define PLL_PWR_PD        (1u << 0)
#define PLL_PWR_POSTDIVPD (1u << 3)
#define PLL_PWR_VCOPD     (1u << 5)

/* clock generators */
#define CLK_REF_CTRL      RP_REG(0x40008030u)
#define CLK_REF_SELECTED  RP_REG(0x40008038u)
#define CLK_SYS_CTRL      RP_REG(0x4000803Cu)
#define CLK_SYS_SELECTED  RP_REG(0x40008044u)
#define CLK_PERI_CTRL     RP_REG(0x40008048u)
#define CLK_REF_SRC_XOSC  2u
#define CLK_SYS_SRC_AUX   1u            /* the aux mux, whose 0 is pll_sys */
#define CLK_PERI_ENABLE   (1u << 11)    /* aux 0: clk_sys */

/* GPIO 0 and 1 as UART0 TX and RX */
#define IO_GPIO0_CTRL     RP_REG(0x40014004u)
#define IO_GPIO1_CTRL     RP_REG(0x4001400Cu)
#define IO_FUNC_UART      2u

/* UART0 (PL011): IRQ 20 */
#define UART0_IRQN        20
#define UART_DR           RP_REG(0x40034000u)
#define UART_FR           RP_REG(0x40034018u)
#define UART_IBRD         RP_REG(0x40034024u)
#define UART_FBRD         RP_REG(0x40034028u)
#define UART_LCR_H        RP_REG(0x4003402Cu)
#define UART_CR           RP_REG(0x40034030u)
#define UART_IMSC         RP_REG(0x40034038u)
#define UART_FR_RXFE      (1u << 4)
#define UART_FR_TXFF      (1u << 5)
#define UART_LCR_H_8N1_FIFO ((3u << 5) | (1u << 4))
#define UART_CR_ENABLE    ((1u << 0) | (1u << 8) | (1u << 9))   /* UARTEN, TXE, RXE */
#define UART_IM_RX        ((1u << 4) | (1u << 6))   /* FIFO level and receive timeout */

/* clk_sys from pll_sys: 12 MHz / 1 * 125 = 1500 MHz VCO, / 6 / 2 = 125 MHz */
#define RP2040_SYS_HZ     125000000u

#endif
