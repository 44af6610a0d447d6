/* fr_device.h - the device side of protocol v1: frames in, scene decode,
 * rows rendered and streamed out. It knows neither the board nor how a pixel
 * is computed; a port supplies the callbacks and the static buffers.
 *
 *     static uint8_t rx[FR_RX_MAX + 8], line[3 * FR_MAX_WIDTH];
 *     static fr_scene scene;
 *     static fr_renderer renderer;
 *     static fr_device dev;
 *     const fr_port port = { my_getc, my_write, my_ticks, "board", "unit", 0 };
 *     fr_device_init(&dev, &port, rx, sizeof rx, line, &scene, &renderer);
 *     fr_device_run(&dev);   // returns only when getc reports failure
 */
#ifndef FR_DEVICE_H
#define FR_DEVICE_H
#include "../core/fr_render.h"
#include "fr_cobs.h"

/* Largest decoded frame the device accepts (type+seq+body+crc), bytes.
 * Announced in HELLO; the host chunks SCENE_SPHERES to fit. */
#ifndef FR_RX_MAX
#define FR_RX_MAX 256
#endif

typedef struct {
    /* Next received byte 0..255; blocks until one arrives. Negative: the
     * link is gone and fr_device_run returns. */
    int (*getc)(void *ctx);
    /* Writes all n bytes (blocking); 0 or a negative error. */
    int (*write)(void *ctx, const uint8_t *buf, size_t n);
    /* Free-running tick counter, monotonic, 64-bit (the port extends any
     * narrower hardware counter). */
    uint64_t (*ticks)(void *ctx);
    const char *board;       /* e.g. "posix", "microbit" */
    const char *tick_unit;   /* what one tick is, e.g. "ns-cpu", "instructions" */
    void *ctx;
} fr_port;

typedef struct {
    const fr_port *port;
    fr_cobs_rx rx;
    fr_cobs_tx tx;
    uint32_t tx_crc;
    uint8_t tx_seq;
    uint8_t *line;
    fr_scene *scene;
    fr_renderer *renderer;
    uint16_t spheres_received;
    bool have_header;
    bool ready;
} fr_device;

void fr_device_init(fr_device *d, const fr_port *port, uint8_t *rx_buf,
                    size_t rx_size, uint8_t *line, fr_scene *scene,
                    fr_renderer *renderer);

/* Handles one decoded frame (payload incl. type, seq and crc). Exposed for
 * the fuzz harness and unit tests; fr_device_run calls it. */
FR_WARN_UNUSED int fr_device_handle(fr_device *d, uint8_t *frame, size_t n);

/* Feeds one received byte; handles a frame when one completes. */
FR_WARN_UNUSED int fr_device_feed(fr_device *d, uint8_t byte);

/* Sends HELLO, then serves requests until getc fails. */
int fr_device_run(fr_device *d);

/* Sends the HELLO frame (at boot, and on HELLO_REQ). */
FR_WARN_UNUSED int fr_device_hello(fr_device *d);

#endif
