/* uart.c - nRF51 UART0 at 115200 8N1, no hardware flow control.
 *
 * The UART holds at most 6 received bytes, so receive is interrupt-driven
 * into the shared ring. When the ring is full the ISR masks its own interrupt
 * and leaves the bytes in the UART: under QEMU that stops the emulator
 * reading the socket (no byte is ever lost); on a board it never happens,
 * because the host sends one request and then waits for the answer. */
#include "nrf51.h"
#include "../common/board.h"
#include "../common/rx_ring.h"

void uart0_irq(void);

void uart0_irq(void)
{
    while (UART_EVENTS_RXDRDY) {
        if (rx_ring_full(&board_rx)) {
            UART_INTENCLR = UART_INT_RXDRDY;   /* resumed by the main loop */
            return;
        }
        UART_EVENTS_RXDRDY = 0;   /* clear before reading RXD (RM 29.4) */
        rx_ring_put(&board_rx, (uint8_t)UART_RXD);
    }
    UART_EVENTS_ERROR = 0;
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
    UART_INTENSET = UART_INT_RXDRDY;
    NVIC_ISER = 1u << UART0_IRQN;
}

void board_uart_write(const uint8_t *p, size_t n)
{
    while (n--) {
        UART_EVENTS_TXDRDY = 0;
        UART_TXD = *p++;
        while (!UART_EVENTS_TXDRDY) {}
    }
}
