/* fr_device.h - the device side of protocol v2: frames in, scene decode,
 * rows rendered and streamed out under the host's credit (flow control). It knows neither the board nor how a pixel
 * is computed; a port supplies the callbacks and the static buffers.
 *
 *     static uint8_t rx[FR_RX_MAX + 8], line[FR_DEVICE_LINE_BYTES];
 *     static fr_scene scene;
 *     static fr_renderer renderer;
 *     static fr_device dev;
 *     static const fr_port port = { my_getc, my_write, my_ticks, "board", "unit", 0 };
 *     fr_device_config cfg = FR_DEVICE_CONFIG(&port, rx, line, &scene, &renderer,
 *                                             my_poll);   // poll: optional, see below
 *     if (fr_device_init(&dev, &cfg) == FR_OK)
 *         fr_device_run(&dev);   // returns only when the link fails
 *
 * Without a poll callback the device reads the host's CREDIT frames only when
 * it runs out of credit (blocking getc); they wait in the port's receive
 * buffer meanwhile, at most 3 frames (30 bytes) by the host's rules.
 */
#ifndef FR_DEVICE_H
#define FR_DEVICE_H
#include "../core/fr_render.h"
#include "fr_cobs.h"
#include "fr_pixels.h"

/* The line buffer a port supplies: one RGB888 row, and the few bytes in front
 * of it that RLE coding in place needs (fr_pixels.h). It is all the device
 * holds of a LINE frame: the frame is COBS-coded from there (fr_cobs_send). */
#define FR_DEVICE_LINE_BYTES (3u * FR_MAX_WIDTH + FR_RLE_SLACK(FR_MAX_WIDTH))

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
    /* FR_STR strings (fr_util.h: in flash where the port keeps constants there) */
    const char *board;       /* e.g. "posix", "microbit" */
    const char *tick_unit;   /* what one tick is, e.g. "ns-cpu", "instructions" */
    void *ctx;
} fr_port;

/* Non-blocking read: the next received byte 0..255, or negative when none is
 * waiting right now. Lets the device take CREDIT frames between lines. */
typedef int (*fr_poll_fn)(void *ctx);

/* the render being streamed: its request, progress and credit */
typedef struct {
    uint16_t row0, count;
    uint8_t format, compress, window, seq;
    bool masked;
    uint16_t sent;       /* LINE frames sent so far */
    uint16_t consumed;   /* lines the host has consumed (CREDIT), cumulative */
    uint16_t k;          /* the row being rendered, from row0 */
    uint64_t start;      /* ticks at the request */
    uint64_t busy;       /* ticks spent in fr_render_row */
} fr_render_job;

/* the largest row mask a RENDER that fits FR_RX_MAX can carry (6 bytes of
 * frame overhead, 7 of fixed fields) */
#define FR_MASK_MAX (FR_RX_MAX - 6 - 7)

typedef struct {
    const fr_port *port;
    fr_poll_fn poll;     /* optional (NULL) */
    fr_cobs_rx rx;
    uint8_t tx_seq;
    uint8_t *line;
    fr_scene *scene;
    fr_renderer *renderer;
    uint16_t spheres_received;
    bool have_header;
    bool ready;
    int scene_err;       /* how the last upload ended, repeated for a repeat */
    int scene_err_index;
    const char *scene_err_what;   /* an FR_STR string */
    size_t pending;      /* a frame in rx.buf that interrupted a render */
    fr_render_job job;
    uint8_t mask[FR_MASK_MAX];
} fr_device;

/* Everything the device is given, in the manner of littlefs's lfs_config:
 * the port, and every buffer with its size. All of it is the caller's and
 * must outlive the device (static, on a board). */
typedef struct {
    const fr_port *port;
    /* One received frame, still COBS-coded; HELLO announces the largest
     * decoded frame it always holds (fr_device_rx_max), at least 16 bytes. */
    uint8_t *rx_buf;
    size_t rx_size;
    /* One rendered row and the slack RLE needs in front of it: at least
     * FR_DEVICE_LINE_BYTES. */
    uint8_t *line;
    size_t line_size;
    fr_scene *scene;         /* the uploaded scene */
    fr_renderer *renderer;   /* its per-frame state (fr_render.h) */
    /* Optional (NULL): a non-blocking read (fr_poll_fn), so CREDIT frames
     * are taken between lines. */
    fr_poll_fn poll;
} fr_device_config;

/* A config of arrays: each buffer's size is its sizeof, so a pointer passed
 * by mistake is refused at init rather than overrun. */
#define FR_DEVICE_CONFIG(port, rx_buf, line, scene, renderer, poll) \
    { (port), (rx_buf), sizeof(rx_buf), (line), sizeof(line), (scene), (renderer), (poll) }

/* Starts the device on cfg: 0, or FR_ERR_INVAL (naming nothing: a port's
 * build error) when a buffer is missing or too small. */
FR_WARN_UNUSED int fr_device_init(fr_device *d, const fr_device_config *cfg);

/* The largest decoded frame (type..crc) the receive buffer always holds, as
 * announced in HELLO (the buffer holds frames still COBS-encoded). */
size_t fr_device_rx_max(const fr_device *d);

/* Handles one decoded frame (payload incl. type, seq and crc). Exposed for
 * the fuzz harness and unit tests; fr_device_run calls it. */
FR_WARN_UNUSED int fr_device_handle(fr_device *d, uint8_t *frame, size_t n);

/* Feeds one received byte; handles a frame when one completes. */
FR_WARN_UNUSED int fr_device_feed(fr_device *d, uint8_t byte);

/* Sends a lone delimiter (ends whatever frame a reset cut short on the
 * host's side) and HELLO, then serves requests until getc fails or a write
 * does; returns that error. */
FR_WARN_UNUSED int fr_device_run(fr_device *d);

/* Sends the HELLO frame (at boot, and on HELLO_REQ). */
FR_WARN_UNUSED int fr_device_hello(fr_device *d);

#endif
