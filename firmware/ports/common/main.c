/* main.c - a board with an interrupt-fed UART ring as an fr_port: the same
 * protocol loop and core as the simulated device, fed by the board's UART ring
 * and tick source. The Cortex-M and RISC-V boards share it; what differs per
 * instruction set (masking interrupts, sleeping) is the arch folder's irq.h.
 *
 * All buffers are static and sized by fr_config.h's limits (set per board
 * with -D in the Makefile), so `make size` shows the whole RAM budget. */
#include "board.h"
#include "rx_ring.h"
#include "irq.h"   /* from the arch folder: -Ifirmware/ports/<arch> */
#include "../../proto/fr_device.h"

rx_ring board_rx;

static uint8_t rx_buf[FR_RX_MAX];
static uint8_t line[FR_DEVICE_LINE_BYTES];
static fr_scene scene;
static fr_renderer renderer;
static fr_device dev;

/* Sleeps until the ring has a byte. The test runs with interrupts masked so
 * a byte arriving between the test and the wait cannot be missed: the wait
 * still wakes on a pending interrupt, which runs as soon as they are unmasked. */
static void wait_for_rx(void)
{
    irq_disable();
    while (rx_ring_empty(&board_rx)) {
        irq_wait();
        irq_enable();
        irq_disable();
    }
    irq_enable();
}

static int port_getc(void *ctx)
{
    uint8_t b;
    (void)ctx;
    wait_for_rx();
    b = rx_ring_get(&board_rx);
    board_uart_rx_resume();
    return b;
}

static int port_write(void *ctx, const uint8_t *p, size_t n)
{
    (void)ctx;
    board_uart_write(p, n);
    return 0;
}

static uint64_t port_ticks(void *ctx)
{
    (void)ctx;
    return board_ticks();
}

int main(void)
{
    static fr_port port;
    board_init();
    port.getc = port_getc;
    port.write = port_write;
    port.ticks = port_ticks;
    port.board = board_name;
    port.tick_unit = board_tick_unit;
    port.ctx = NULL;
    fr_device_init(&dev, &port, rx_buf, sizeof rx_buf, line, &scene, &renderer);
    fr_device_run(&dev);   /* getc never fails on a board: serves forever */
    for (;;) irq_wait();
}
