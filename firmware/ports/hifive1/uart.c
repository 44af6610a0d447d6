/* uart.c - FE310 UART0 at 115200 8N1, no flow control.
 *
 * The UART's receive FIFO holds 8 bytes, so receive is interrupt-driven into
 * the shared ring. When the ring is full the handler masks the watermark
 * interrupt and leaves the bytes in the FIFO: under QEMU that stops the
 * emulator reading the socket (no byte is lost); on a board it never happens,
 * because the host sends one request and then waits for the answer. */
#include "fe310.h"
#include "../common/board.h"
#include "../common/rx_ring.h"

void uart_init(void);
void board_external_irq(void);

void board_external_irq(void)
{
    uint32_t src = PLIC_CLAIM;
    if (src == UART0_IRQ) {
        for (;;) {
            uint32_t v;
            if (rx_ring_full(&board_rx)) {
                UART_IE = 0u;   /* resumed by the main loop */
                break;
            }
            v = UART_RXDATA;   /* pops a byte, or says the FIFO is empty */
            if (v & UART_FIFO_FLAG) break;
            rx_ring_put(&board_rx, (uint8_t)v);
        }
    }
    PLIC_CLAIM = src;   /* complete; a source still asserted is pending again */
}

void board_uart_rx_resume(void)
{
    UART_IE = UART_IE_RXWM;
}

void uart_init(void)
{
    UART_DIV = FE310_TLCLK_HZ / 115200u - 1u;
    UART_TXCTRL = UART_TXEN;    /* one stop bit, no TX watermark */
    UART_RXCTRL = UART_RXEN;    /* watermark 0: an interrupt for any byte */
    UART_IE = UART_IE_RXWM;
}

void board_uart_write(const uint8_t *p, size_t n)
{
    while (n--) {
        while (UART_TXDATA & UART_FIFO_FLAG) {}
        UART_TXDATA = *p++;
    }
}
