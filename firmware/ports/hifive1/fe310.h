/* fe310.h - the few FE310-G002 registers this port uses (SiFive FE310-G002
 * manual: UART chapter, PLIC chapter; the memory map as QEMU's sifive_e has it). */
#ifndef FE310_H
#define FE310_H
#include <stdint.h>

#define FE310_REG(addr) (*(volatile uint32_t *)(addr))

/* UART0 */
#define UART0_BASE    0x10013000u
#define UART_TXDATA   FE310_REG(UART0_BASE + 0x00u)   /* bit 31: FIFO full */
#define UART_RXDATA   FE310_REG(UART0_BASE + 0x04u)   /* bit 31: FIFO empty; reading pops */
#define UART_TXCTRL   FE310_REG(UART0_BASE + 0x08u)
#define UART_RXCTRL   FE310_REG(UART0_BASE + 0x0Cu)
#define UART_IE       FE310_REG(UART0_BASE + 0x10u)
#define UART_DIV      FE310_REG(UART0_BASE + 0x18u)
#define UART_FIFO_FLAG 0x80000000u
#define UART_TXEN     1u
#define UART_RXEN     1u
#define UART_IE_RXWM  2u    /* receive watermark: more than rxcnt (0) bytes waiting */

/* PLIC: UART0 is global interrupt 3 */
#define PLIC_BASE       0x0C000000u
#define UART0_IRQ       3u
#define PLIC_PRIORITY(n) FE310_REG(PLIC_BASE + 4u * (n))
#define PLIC_ENABLE0    FE310_REG(PLIC_BASE + 0x2000u)
#define PLIC_THRESHOLD  FE310_REG(PLIC_BASE + 0x200000u)
#define PLIC_CLAIM      FE310_REG(PLIC_BASE + 0x200004u)

/* the bus clock the UART divides; 16 MHz out of reset from the HFROSC on a
 * board (the bootloader may raise it; QEMU ignores the divisor) */
#define FE310_TLCLK_HZ  16000000u

#endif
