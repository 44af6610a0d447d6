/* main.c - a Cortex-M board as an fr_port: the same protocol loop and core as
 * the simulated device, fed by the board's UART ring and tick source.
 *
 * All buffers are static and sized by fr_config.h's limits (set per board
 * with -D in the Makefile), so `make size` shows the whole RAM budget. */
#include "board.h"
#include "rx_ring.h"
#include "../../proto/fr_device.h"

rx_ring board_rx;

static uint8_t rx_buf[FR_RX_MAX];
static uint8_t line[FR_DEVICE_LINE_BYTES];
static fr_scene scene;
static fr_renderer renderer;
static fr_device dev;

/* Sleeps until the ring has a byte. The test runs with interrupts masked so
 * a byte arriving between the test and WFI cannot be missed: WFI still wakes
 * on a pending interrupt, which runs as soon as they are unmasked. */
static void wait_for_rx(void)
{
    __asm__ volatile("cpsid i" ::: "memory");
    while (rx_ring_empty(&board_rx)) {
        __asm__ volatile("wfi");
        __asm__ volatile("cpsie i" ::: "memory");
        __asm__ volatile("cpsid i" ::: "memory");
    }
    __asm__ volatile("cpsie i" ::: "memory");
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

/* Out of line: the config is on the stack only while the device starts, not
 * under main's frame while it serves (the stack is budgeted to the byte). */
FR_NOINLINE static int device_init(void)
{
    static fr_port port;
    /* no poll: CREDIT frames wait in the ring (board.h sizes it) */
    fr_device_config cfg = FR_DEVICE_CONFIG(&port, rx_buf, line, &scene, &renderer, NULL);
    port.getc = port_getc;
    port.write = port_write;
    port.ticks = port_ticks;
    port.board = board_name;
    port.tick_unit = board_tick_unit;
    port.ctx = NULL;
    return fr_device_init(&dev, &cfg);
}

int main(void)
{
    board_init();
    /* getc never fails on a board and writes block: run returns only if a
     * write fails, and then serving again (delimiter, boot HELLO) is all
     * there is to do */
    if (device_init() == FR_OK)
        while (fr_device_run(&dev) < 0) {}
    for (;;) __asm__ volatile("wfi");
}
