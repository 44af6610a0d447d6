/* uart.c - nRF51 UART0 at 115200 8N1, no hardware flow control.
 *
 * The UART holds at most 6 received bytes, so receive is interrupt-driven
 * into the shared ring. When the ring is full the ISR masks its own interrupt
 * and leaves the bytes in the UART: under QEMU that stops the emulator
 * reading the socket (no byte is ever lost); on a board it never happens,
 * because the host sends one request and then waits for the answer.
 *
 * Transmit is interrupt-driven too, from the shared tx_ring (TXDRDY: the byte
 * in TXD has gone), so a line leaves while the next one renders. */
#include "nrf51.h"
#include "../common/board.h"
#include "../common/rx_ring.h"
#include "../common/tx_ring.h"

tx_ring board_tx = { 0, 0, true, { 0 } };

void uart0_irq(void);

void uart0_irq(void)
{
    while (UART_EVENTS_RXDRDY) {
        if (rx_ring_full(&board_rx)) {
            UART_INTENCLR = UART_INT_RXDRDY;   /* resumed by the main loop */
            break;
        }
        UART_EVENTS_RXDRDY = 0;   /* clear before reading RXD (RM 29.4) */
        rx_ring_put(&board_rx, (uint8_t)UART_RXD);
    }
    UART_EVENTS_ERROR = 0;
    if (UART_EVENTS_TXDRDY) {
        UART_EVENTS_TXDRDY = 0;
        if (tx_ring_empty(&board_tx)) board_tx.idle = true;
        else UART_TXD = tx_ring_next(&board_tx);
    }
}

void tx_ring_start(void)
{
    UART_TXD = tx_ring_next(&board_tx);
}

void board_uart_rx_resume(void)
{
    UART_INTENSET = UART_INT_RXDRDY;
}

void uart_init(void);

void uart_init(void)
{
    GPIO_OUTSET = 1u << MICROBIT_PIN_TX;   /* idle high before the UART takes it */
    GPIO_DIRSET = 1u << MICROBIT_PIN_TX;
    UART_PSELTXD = MICROBIT_PIN_TX;
    UART_PSELRXD = MICROBIT_PIN_RX;
    UART_BAUDRATE = UART_BAUD_115200;
    UART_CONFIG = 0;                        /* no parity, no RTS/CTS */
    UART_ENABLE = 4;
    UART_EVENTS_RXDRDY = 0;
    UART_EVENTS_TXDRDY = 0;
    UART_TASKS_STARTTX = 1;
    UART_TASKS_STARTRX = 1;
    UART_INTENSET = UART_INT_RXDRDY | UART_INT_TXDRDY;
    NVIC_ISER = 1u << UART0_IRQN;
}

void board_uart_write(const uint8_t *p, size_t n)
{
    tx_ring_write(p, n);
}
