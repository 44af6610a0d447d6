#include "fr_device.h"
#include "fr_crc32.h"
#include "fr_scene_decode.h"
#include "fr_wire.h"

void fr_device_init(fr_device *d, const fr_port *port, uint8_t *rx_buf,
                    size_t rx_size, uint8_t *line, fr_scene *scene,
                    fr_renderer *renderer)
{
    d->port = port;
    fr_cobs_rx_init(&d->rx, rx_buf, rx_size);
    d->tx_seq = 0;
    d->line = line;
    d->scene = scene;
    d->renderer = renderer;
    d->spheres_received = 0;
    d->have_header = false;
    d->ready = false;
}

/* --- framing out: type, seq, body..., crc; streamed through COBS --- */

static void frame_begin(fr_device *d, uint8_t type)
{
    uint8_t head[2];
    head[0] = type;
    head[1] = d->tx_seq++;
    fr_cobs_tx_begin(&d->tx, d->port->write, d->port->ctx);
    d->tx_crc = fr_crc32_update(FR_CRC32_INIT, head, 2);
    fr_cobs_tx_bytes(&d->tx, head, 2);
}

static void frame_bytes(fr_device *d, const uint8_t *p, size_t n)
{
    d->tx_crc = fr_crc32_update(d->tx_crc, p, n);
    fr_cobs_tx_bytes(&d->tx, p, n);
}

static void frame_str(fr_device *d, const char *s)
{
    size_t n = strlen(s);
    uint8_t len = (uint8_t)(n > 255 ? 255 : n);
    frame_bytes(d, &len, 1);
    frame_bytes(d, (const uint8_t *)s, len);
}

static int frame_end(fr_device *d)
{
    uint8_t crc[4];
    fr_put_u32(crc, FR_CRC32_FINAL(d->tx_crc));
    fr_cobs_tx_bytes(&d->tx, crc, 4);
    return fr_cobs_tx_end(&d->tx);
}

static int send_error(fr_device *d, int code, uint8_t req, int index,
                      const char *what)
{
    uint8_t b[5];
    int16_t c = (int16_t)code;
    fr_put_u16(b, (uint16_t)c);
    b[2] = req;
    fr_put_u16(b + 3, (uint16_t)(int16_t)index);
    frame_begin(d, FR_MSG_ERROR);
    frame_bytes(d, b, 5);
    frame_str(d, what);
    return frame_end(d);
}

static int send_ack(fr_device *d, uint8_t req, uint16_t value)
{
    uint8_t b[3];
    b[0] = req;
    fr_put_u16(b + 1, value);
    frame_begin(d, FR_MSG_ACK);
    frame_bytes(d, b, 3);
    return frame_end(d);
}

int fr_device_hello(fr_device *d)
{
    uint8_t b[14];
    b[0] = FR_PROTO_VERSION;
    b[1] = FR_PROFILE;          /* fr_config.h: 1 fx64, 2 fx32, 3 f32 */
    b[2] = FR_COORD_FRAC;
    b[3] = FR_COEF_FRAC;
    fr_put_u16(b + 4, FR_MAX_SPHERES);
    b[6] = FR_MAX_LIGHTS;
    fr_put_u16(b + 7, FR_MAX_WIDTH);
    b[9] = (uint8_t)FR_FEATURES_COMPILED;
    b[10] = FR_PIX_RGB888;
    fr_put_u16(b + 11, (uint16_t)d->rx.size);
    b[13] = 0;  /* reserved */
    frame_begin(d, FR_MSG_HELLO);
    frame_bytes(d, b, sizeof b);
    frame_str(d, FR_PROFILE_NAME);
    frame_str(d, d->port->board);
    frame_str(d, d->port->tick_unit);
    return frame_end(d);
}

static int do_render(fr_device *d, const uint8_t *b, size_t n)
{
    uint16_t row0, count, j;
    uint64_t busy = 0, start;
    uint8_t head[3], done[20];
    int err;
    if (n != 5) return send_error(d, FR_ERR_INVAL, FR_MSG_RENDER, -1, "render");
    if (!d->ready) return send_error(d, FR_ERR_NOSCENE, FR_MSG_RENDER, -1, "scene");
    row0 = fr_get_u16(b);
    count = fr_get_u16(b + 2);
    if (b[4] != FR_PIX_RGB888)
        return send_error(d, FR_ERR_NOTSUP, FR_MSG_RENDER, -1, "format");
    if (count == 0 || (uint32_t)row0 + count > d->scene->height)
        return send_error(d, FR_ERR_RANGE, FR_MSG_RENDER, -1, "rows");
    start = d->port->ticks(d->port->ctx);
    for (j = row0; j < row0 + count; j++) {
        uint64_t t0 = d->port->ticks(d->port->ctx);
        err = fr_render_row(d->renderer, j, d->line);
        busy += d->port->ticks(d->port->ctx) - t0;
        if (err != FR_OK) return send_error(d, err, FR_MSG_RENDER, j, "row");
        fr_put_u16(head, j);
        head[2] = FR_PIX_RGB888;
        frame_begin(d, FR_MSG_LINE);
        frame_bytes(d, head, 3);
        frame_bytes(d, d->line, (size_t)3 * d->scene->width);
        err = frame_end(d);
        if (err < 0) return err;
    }
    fr_put_u32(done, (uint32_t)busy);
    fr_put_u32(done + 4, (uint32_t)(busy >> 32));
    busy = d->port->ticks(d->port->ctx) - start;
    fr_put_u32(done + 8, (uint32_t)busy);
    fr_put_u32(done + 12, (uint32_t)(busy >> 32));
    fr_put_u16(done + 16, row0);
    fr_put_u16(done + 18, count);
    frame_begin(d, FR_MSG_DONE);
    frame_bytes(d, done, sizeof done);
    frame_str(d, d->port->tick_unit);
    return frame_end(d);
}

int fr_device_handle(fr_device *d, uint8_t *f, size_t n)
{
    uint8_t type;
    const uint8_t *body;
    size_t blen;
    const char *bad = "?";
    int err, index = -1;
    if (n < FR_FRAME_OVERHEAD) return FR_ERR_PROTO;
    if (FR_CRC32_FINAL(fr_crc32_update(FR_CRC32_INIT, f, n - 4)) !=
        fr_get_u32(f + n - 4))
        return FR_ERR_CRC;   /* silently dropped: the host times out and retries */
    type = f[0];
    body = f + 2;
    blen = n - FR_FRAME_OVERHEAD;
    switch (type) {
    case FR_MSG_HELLO_REQ:
        return fr_device_hello(d);
    case FR_MSG_SCENE_HEADER:
        d->ready = false;
        d->have_header = false;
        d->spheres_received = 0;
        err = fr_scene_decode_header(d->scene, body, blen, &bad);
        if (err != FR_OK) return send_error(d, err, type, -1, bad);
        d->have_header = true;
        if (d->scene->nspheres == 0) goto complete;
        return send_ack(d, type, 0);
    case FR_MSG_SCENE_SPHERES:
        if (!d->have_header)
            return send_error(d, FR_ERR_BUSY, type, -1, "header");
        err = fr_scene_decode_spheres(d->scene, &d->spheres_received, body, blen, &bad);
        if (err != FR_OK) return send_error(d, err, type, -1, bad);
        if (d->spheres_received < d->scene->nspheres)
            return send_ack(d, type, d->spheres_received);
        goto complete;
    case FR_MSG_RENDER:
        return do_render(d, body, blen);
    default:
        return send_error(d, FR_ERR_PROTO, type, -1, "type");
    }
complete:
    err = fr_scene_check(d->scene, &bad, &index);
    if (err == FR_OK) err = fr_render_begin(d->renderer, d->scene);
    if (err != FR_OK) return send_error(d, err, type, index, bad);
    d->ready = true;
    return send_ack(d, type, d->spheres_received);
}

int fr_device_feed(fr_device *d, uint8_t byte)
{
    int n = fr_cobs_rx_byte(&d->rx, byte);
    if (n <= 0) return n;
    return fr_device_handle(d, d->rx.buf, (size_t)n);
}

int fr_device_run(fr_device *d)
{
    int err = fr_device_hello(d);
    for (;;) {
        int c = d->port->getc(d->port->ctx);
        if (c < 0) return c;
        err = fr_device_feed(d, (uint8_t)c);
        if (err == FR_ERR_IO) return err;
    }
}
