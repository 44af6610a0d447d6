/* cmsdk.h - the registers this port touches on the Arm MPS2 FPGA images
 * AN385 (Cortex-M3) and AN386 (Cortex-M4): CMSDK APB UART0 (the core's own
 * are in cortex-m/scs.h). Both images run at 25 MHz and share this memory map. */
#ifndef CMSDK_H
#define CMSDK_H
#include <stdint.h>
#include "../cortex-m/scs.h"

#define REG(addr) (*(volatile uint32_t *)(addr))

#define MPS2_SYSCLK_HZ   25000000u

/* CMSDK APB UART0: receive IRQ 0, transmit IRQ 1 */
#define UART0_RX_IRQN    0
#define UART0_TX_IRQN    1
#define UART_DATA        REG(0x40004000u)
#define UART_STATE       REG(0x40004004u)
#define UART_STATE_TXFULL (1u << 0)
#define UART_STATE_RXFULL (1u << 1)
#define UART_CTRL        REG(0x40004008u)
#define UART_CTRL_TXEN   (1u << 0)
#define UART_CTRL_RXEN   (1u << 1)
#define UART_CTRL_TXINT  (1u << 2)
#define UART_CTRL_RXINT  (1u << 3)
#define UART_INTCLEAR    REG(0x4000400Cu)
#define UART_INT_TX      (1u << 0)
#define UART_INT_RX      (1u << 1)
#define UART_BAUDDIV     REG(0x40004010u)

#endif
