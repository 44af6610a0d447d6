/* uart.c - CMSDK APB UART0 at 115200 8N1.
 *
 * The CMSDK UART has a single-byte receive register, so receive is
 * interrupt-driven into the shared ring. When the ring is full the ISR masks
 * its interrupt and leaves the byte in the register: the UART then refuses
 * the next one (under QEMU the emulator stops reading the socket), so no
 * byte is lost; the main loop unmasks it after taking a byte.
 *
 * Transmit is interrupt-driven too, from the shared tx_ring (the TX interrupt:
 * the byte in DATA has gone), so a line leaves while the next one renders. */
#include "cmsdk.h"
#include "../common/board.h"
#include "../common/rx_ring.h"
#include "../common/tx_ring.h"

tx_ring board_tx = { 0, 0, true, { 0 } };

void uart0_rx_irq(void);
void uart0_tx_irq(void);
void uart_init(void);

void uart0_rx_irq(void)
{
    UART_INTCLEAR = UART_INT_RX;
    while (UART_STATE & UART_STATE_RXFULL) {
        if (rx_ring_full(&board_rx)) {
            UART_CTRL &= ~UART_CTRL_RXINT;
            return;
        }
        rx_ring_put(&board_rx, (uint8_t)UART_DATA);
    }
}

void uart0_tx_irq(void)
{
    UART_INTCLEAR = UART_INT_TX;
    if (tx_ring_empty(&board_tx)) board_tx.idle = true;
    else UART_DATA = tx_ring_next(&board_tx);
}

void tx_ring_start(void)
{
    UART_DATA = tx_ring_next(&board_tx);
}

void board_uart_rx_resume(void)
{
    if (!(UART_CTRL & UART_CTRL_RXINT)) {
        /* A byte that arrived while masked raised no interrupt: take it here,
         * with interrupts masked, or the ISR (fired by the next byte) could
         * interleave with this call on the ring's head. */
        __asm__ volatile("cpsid i" ::: "memory");
        UART_CTRL |= UART_CTRL_RXINT;
        if (UART_STATE & UART_STATE_RXFULL) uart0_rx_irq();
        __asm__ volatile("cpsie i" ::: "memory");
    }
}

void uart_init(void)
{
    UART_BAUDDIV = MPS2_SYSCLK_HZ / 115200u;
    UART_CTRL = UART_CTRL_TXEN | UART_CTRL_RXEN | UART_CTRL_RXINT | UART_CTRL_TXINT;
    NVIC_ISER0 = (1u << UART0_RX_IRQN) | (1u << UART0_TX_IRQN);
}

void board_uart_write(const uint8_t *p, size_t n)
{
    tx_ring_write(p, n);
}
