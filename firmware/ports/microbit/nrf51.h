/* nrf51.h - the few nRF51822 registers this port touches (nRF51 Series
 * Reference Manual v3.0). Tasks are triggered by writing 1, events are
 * cleared by writing 0. */
#ifndef NRF51_H
#define NRF51_H
#include <stdint.h>

#define REG(addr) (*(volatile uint32_t *)(addr))

/* CLOCK: start the 16 MHz crystal, so the UART baud rate and the timer are
 * crystal-accurate rather than from the +-few-% RC oscillator */
#define CLOCK_TASKS_HFCLKSTART   REG(0x40000000u)
#define CLOCK_EVENTS_HFCLKSTARTED REG(0x40000100u)

/* UART0, IRQ 2 */
#define UART0_IRQN               2
#define UART_TASKS_STARTRX       REG(0x40002000u)
#define UART_TASKS_STARTTX       REG(0x40002008u)
#define UART_EVENTS_RXDRDY       REG(0x40002108u)
#define UART_EVENTS_TXDRDY       REG(0x4000211Cu)
#define UART_EVENTS_ERROR        REG(0x40002124u)
#define UART_INTENSET            REG(0x40002304u)
#define UART_INTENCLR            REG(0x40002308u)
#define UART_INT_RXDRDY          (1u << 2)
#define UART_INT_TXDRDY          (1u << 7)
#define UART_ERRORSRC            REG(0x40002480u)
#define UART_ENABLE              REG(0x40002500u)
#define UART_PSELTXD             REG(0x4000250Cu)
#define UART_PSELRXD             REG(0x40002514u)
#define UART_RXD                 REG(0x40002518u)
#define UART_TXD                 REG(0x4000251Cu)
#define UART_BAUDRATE            REG(0x40002524u)
#define UART_BAUD_115200         0x01D7E000u
#define UART_CONFIG              REG(0x4000256Cu)

/* TIMER0: the only nRF51 timer with a 32-bit mode */
#define TIMER0_TASKS_START       REG(0x40008000u)
#define TIMER0_TASKS_CLEAR       REG(0x4000800Cu)
#define TIMER0_TASKS_CAPTURE0    REG(0x40008040u)
#define TIMER0_MODE              REG(0x40008504u)
#define TIMER0_BITMODE           REG(0x40008508u)
#define TIMER0_PRESCALER         REG(0x40008510u)
#define TIMER0_CC0               REG(0x40008540u)

/* GPIO: the UART pins */
#define GPIO_OUTSET              REG(0x50000508u)
#define GPIO_DIRSET              REG(0x50000518u)

/* micro:bit v1: the interface chip's USB serial is wired to P0.24 (TX from
 * the nRF51) and P0.25 (RX) */
#define MICROBIT_PIN_TX          24u
#define MICROBIT_PIN_RX          25u

/* Cortex-M0 NVIC */
#define NVIC_ISER                REG(0xE000E100u)

#endif
