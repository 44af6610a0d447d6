/* uart.c - RP2040 UART0 (PL011) on GPIO 0 (TX) and 1 (RX), 115200 8N1.
 *
 * The PL011's receive FIFO holds 32 bytes, so receive is interrupt-driven into
 * the shared ring. When the ring is full the handler masks its interrupts and
 * leaves the bytes in the FIFO; the main loop unmasks them after taking a
 * byte. The rp2040js harness feeds the FIFO only while it has room, as QEMU's
 * UARTs hold the sender off; a real Pico's host sends one request and then
 * waits for the answer. */
#include "rp2040.h"
#include "../common/board.h"
#include "../common/rx_ring.h"

void uart_init(void);
void uart0_irq(void);

void uart0_irq(void)
{
    while (!(UART_FR & UART_FR_RXFE)) {
        if (rx_ring_full(&board_rx)) {
            UART_IMSC = 0u;   /* resumed by the main loop */
            return;
        }
        rx_ring_put(&board_rx, (uint8_t)UART_DR);
    }
}

void board_uart_rx_resume(void)
{
    UART_IMSC = UART_IM_RX;   /* still-waiting bytes raise the interrupt at once */
}

void uart_init(void)
{
    /* divisor 125e6 / (16 * 115200) = 67.817: 67 and 52/64 */
    UART_IBRD = 67u;
    UART_FBRD = 52u;
    UART_LCR_H = UART_LCR_H_8N1_FIFO;   /* after the divisors: it latches them */
    UART_CR = UART_CR_ENABLE;
    IO_GPIO0_CTRL = IO_FUNC_UART;
    IO_GPIO1_CTRL = IO_FUNC_UART;
    UART_IMSC = UART_IM_RX;
    NVIC_ISER0 = 1u << UART0_IRQN;
}

void board_uart_write(const uint8_t *p, size_t n)
{
    while (n--) {
        while (UART_FR & UART_FR_TXFF) {}
        UART_DR = *p++;
    }
}
