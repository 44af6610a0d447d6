/* main.c - the Arduino Uno (ATmega328P, 2 KB RAM) as an fr_port: the same
 * protocol loop and core as the simulated device, over USART0, timed by
 * Timer1 in CPU cycles.
 *
 * Every buffer is static and sized by the limits the build passes with -D
 * (uno.mk), so .data + .bss is the whole RAM budget but the stack; HELLO
 * announces those limits and the host refuses any scene beyond them. */
#include <avr/interrupt.h>

#include "uno.h"
#include "../../proto/fr_device.h"

static uint8_t rx_buf[FR_RX_MAX];
static uint8_t line[FR_DEVICE_LINE_BYTES];
static fr_scene scene;
static fr_renderer renderer;
static fr_device dev;
static fr_port port;

static int port_getc(void *ctx)
{
    (void)ctx;
    return uno_uart_getc();
}

static int port_write(void *ctx, const uint8_t *p, size_t n)
{
    (void)ctx;
    uno_uart_write(p, n);
    return 0;
}

/* CREDIT frames between lines, so the small ring never holds more than one */
static int port_poll(void *ctx)
{
    (void)ctx;
    return uno_uart_poll();
}

static uint64_t port_ticks(void *ctx)
{
    (void)ctx;
    return uno_ticks();
}

/* Out of line: the config is on the stack only while the device starts, not
 * under main's frame while it serves (2 KB of RAM). */
FR_NOINLINE static int device_init(void)
{
    fr_device_config cfg;   /* field by field: an initializer would be a copy in .data (RAM) */
    port.getc = port_getc;
    port.write = port_write;
    port.ticks = port_ticks;
    port.board = FR_STR("uno");        /* in flash: uno_rom.h */
    port.tick_unit = FR_STR("cycles");
    port.ctx = NULL;
    cfg.port = &port;
    cfg.rx_buf = rx_buf;
    cfg.rx_size = sizeof rx_buf;
    cfg.line = line;
    cfg.line_size = sizeof line;
    cfg.scene = &scene;
    cfg.renderer = &renderer;
    cfg.poll = port_poll;
    return fr_device_init(&dev, &cfg);
}

int main(void)
{
    uno_uart_init();
    uno_ticks_init();
    sei();
    /* getc never fails on a board and writes block: run returns only if a
     * write fails, and then serving again (delimiter, boot HELLO) is all
     * there is to do */
    if (device_init() == FR_OK)
        while (fr_device_run(&dev) < 0) {}
    for (;;) {}
}
