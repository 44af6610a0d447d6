#include "fr_device.h"
#include "fr_crc32.h"
#include "fr_pixels.h"
#include "fr_scene_decode.h"
#include "fr_wire.h"

/* The receive buffer holds a frame COBS-encoded: n decoded bytes take up to
 * n + 1 + n / 254. HELLO announces the largest n that always fits. */
static size_t decoded_max(size_t size)
{
    size_t n = size;
    while (n > 0 && n + 1 + n / 254 > size) n--;
    return n;
}

size_t fr_device_rx_max(const fr_device *d)
{
    return decoded_max(d->rx.size);
}

int fr_device_init(fr_device *d, const fr_device_config *cfg)
{
    if (!cfg->port || !cfg->rx_buf || decoded_max(cfg->rx_size) < 16 || !cfg->line ||
        cfg->line_size < FR_DEVICE_LINE_BYTES || !cfg->scene || !cfg->renderer)
        return FR_ERR_INVAL;
    d->port = cfg->port;
    fr_cobs_rx_init(&d->rx, cfg->rx_buf, cfg->rx_size);
    d->tx_seq = 0;
    d->line = cfg->line;
    d->scene = cfg->scene;
    d->renderer = cfg->renderer;
    d->spheres_received = 0;
    d->have_header = false;
    d->ready = false;
    d->poll = cfg->poll;
    d->pending = 0;
    d->scene_err = FR_OK;
    d->scene_err_index = -1;
    d->scene_err_what = FR_STR("");
    memset(&d->job, 0, sizeof d->job);
    return FR_OK;
}

/* --- framing out: type, seq, body..., crc; COBS-coded straight from where
 * the pieces are (fr_cobs_send), so the device holds no transmit buffer --- */

#define BODY_SLICES_MAX 8

static fr_slice ram_slice(const void *p, size_t n)
{
    fr_slice s;
    s.p = (const uint8_t *)p;
    s.n = n;
    s.rom = false;
    return s;
}

/* a str field (len:u8, then the bytes) of an FR_STR string: two slices, the
 * length byte kept in *len */
static void str_slices(fr_slice *sp, uint8_t *len, const char *s)
{
    size_t n = fr_rom_strlen(s);
    *len = (uint8_t)(n > 255 ? 255 : n);
    sp[0] = ram_slice(len, 1);
    sp[1].p = (const uint8_t *)s;
    sp[1].n = *len;
    sp[1].rom = true;
}

FR_WARN_UNUSED static int send_frame(fr_device *d, uint8_t type, const fr_slice *body, size_t nbody)
{
    fr_slice sp[BODY_SLICES_MAX + 2];
    uint8_t head[2], crc[4];
    uint32_t reg;
    size_t i, k;
    FR_ASSERT(nbody <= BODY_SLICES_MAX);
    head[0] = type;
    head[1] = d->tx_seq++;
    sp[0] = ram_slice(head, 2);
    reg = fr_crc32_update(FR_CRC32_INIT, head, 2);
    for (i = 0; i < nbody; i++) {
        sp[i + 1] = body[i];
        if (!body[i].rom) {
            reg = fr_crc32_update(reg, body[i].p, body[i].n);
        } else {
            for (k = 0; k < body[i].n; k++) {
                uint8_t b = FR_ROM_READ_U8(body[i].p + k);
                reg = fr_crc32_update(reg, &b, 1);
            }
        }
    }
    fr_put_u32(crc, FR_CRC32_FINAL(reg));
    sp[nbody + 1] = ram_slice(crc, 4);
    return fr_cobs_send(d->port->write, d->port->ctx, sp, nbody + 2);
}

FR_WARN_UNUSED static int send_error(fr_device *d, int code, uint8_t req, int index,
                      const char *what)
{
    uint8_t b[5], len;
    fr_slice sp[3];
    int16_t c = (int16_t)code;
    fr_put_u16(b, (uint16_t)c);
    b[2] = req;
    fr_put_u16(b + 3, (uint16_t)(int16_t)index);
    sp[0] = ram_slice(b, 5);
    str_slices(sp + 1, &len, what);
    return send_frame(d, FR_MSG_ERROR, sp, 3);
}

FR_WARN_UNUSED static int send_ack(fr_device *d, uint8_t req, uint16_t value)
{
    uint8_t b[3];
    fr_slice sp;
    b[0] = req;
    fr_put_u16(b + 1, value);
    sp = ram_slice(b, 3);
    return send_frame(d, FR_MSG_ACK, &sp, 1);
}

FR_WARN_UNUSED static int hello(fr_device *d, uint8_t boot)
{
    uint8_t b[14], len[3];
    fr_slice sp[8];
    b[0] = FR_PROTO_VERSION;
    b[1] = FR_PROFILE;          /* fr_config.h: 1 fx64, 2 fx32, 3 f32 */
    b[2] = FR_COORD_FRAC;
    b[3] = FR_COEF_FRAC;
    fr_put_u16(b + 4, FR_MAX_SPHERES);
    b[6] = FR_MAX_LIGHTS;
    fr_put_u16(b + 7, FR_MAX_WIDTH);
    b[9] = (uint8_t)FR_FX_COMPILED;
    b[10] = FR_PIX_RGB888 | FR_PIX_RGB565;
    fr_put_u16(b + 11, (uint16_t)fr_device_rx_max(d));
    b[13] = (1u << FR_COMP_NONE) | (1u << FR_COMP_RLE);  /* compressions */
    sp[0] = ram_slice(b, sizeof b);
    str_slices(sp + 1, &len[0], FR_STR(FR_PROFILE_NAME));
    str_slices(sp + 3, &len[1], d->port->board);
    str_slices(sp + 5, &len[2], d->port->tick_unit);
    /* 1 at boot: a host tells a device that reset from a late answer */
    sp[7] = ram_slice(&boot, 1);
    return send_frame(d, FR_MSG_HELLO, sp, 8);
}

int fr_device_hello(fr_device *d)
{
    return hello(d, 0);
}

/* --- rendering under credit ------------------------------------------------ */

static bool crc_ok(const uint8_t *f, size_t n)
{
    return n >= FR_FRAME_OVERHEAD &&
           FR_CRC32_FINAL(fr_crc32_update(FR_CRC32_INIT, f, n - 4)) ==
               fr_get_u32(f + n - 4);
}

static bool have_credit(const fr_device *d)
{
    return (uint32_t)d->job.sent < (uint32_t)d->job.consumed + d->job.window;
}

/* Reads what the host sent while a render streams: blocking (out of credit)
 * or through the port's poll (between lines). CREDIT for this render raises
 * the credit; any other intact frame stops the render and is handled after
 * it (d->pending); garbage is skipped up to the next delimiter. Returns 1 to
 * stop, 0 to go on, or a negative error. */
FR_WARN_UNUSED static int take_input(fr_device *d, bool block)
{
    for (;;) {
        int c, n;
        if (block) {
            if (have_credit(d)) return 0;
            c = d->port->getc(d->port->ctx);
            if (c < 0) return FR_ERR_IO;
        } else {
            if (!d->poll) return 0;
            c = d->poll(d->port->ctx);
            if (c < 0) return 0;
        }
        n = fr_cobs_rx_byte(&d->rx, (uint8_t)c);
        if (n <= 0 || !crc_ok(d->rx.buf, (size_t)n)) continue;
        if (d->rx.buf[0] == FR_MSG_CREDIT && n == FR_FRAME_OVERHEAD + 3) {
            /* cumulative, so a lost CREDIT is healed by the next one; never
             * more than was sent, and only for this render (its seq) */
            uint16_t c16 = fr_get_u16(d->rx.buf + 3);
            if (d->rx.buf[2] == d->job.seq && c16 > d->job.consumed && c16 <= d->job.sent)
                d->job.consumed = c16;
            continue;
        }
        d->pending = (size_t)n;
        return 1;
    }
}

/* The row is in d->line + FR_RLE_SLACK(width) as RGB888 (do_render); RGB565
 * and RLE code it in place (fr_pixels.h), and the frame is sent from there. */
FR_WARN_UNUSED static int send_line(fr_device *d, uint16_t j)
{
    uint8_t head[4];
    fr_slice sp[2];
    uint16_t w = d->scene->width;
    uint8_t *px = d->line + FR_RLE_SLACK(w);
    size_t bpp = 3;
    if (d->job.format == FR_PIX_RGB565) bpp = fr_pixels_to_rgb565(px, w);
    fr_put_u16(head, j);
    head[2] = d->job.format;
    head[3] = d->job.compress;
    sp[0] = ram_slice(head, 4);
    if (d->job.compress == FR_COMP_RLE)
        sp[1] = ram_slice(d->line, fr_pixels_rle(d->line, w, bpp));
    else
        sp[1] = ram_slice(px, bpp * w);
    return send_frame(d, FR_MSG_LINE, sp, 2);
}

static bool wanted(const fr_device *d, uint16_t k)
{
    return !d->job.masked || (d->mask[k >> 3] >> (k & 7)) & 1u;
}

/* Kept out of do_render, whose frame is on the stack while rows render: the
 * stack's deepest point is under fr_render_row. */
FR_WARN_UNUSED FR_NOINLINE static int send_done(fr_device *d, uint64_t busy, uint64_t total)
{
    uint8_t done[20], len;
    fr_slice sp[3];
    fr_put_u32(done, (uint32_t)busy);
    fr_put_u32(done + 4, (uint32_t)(busy >> 32));
    fr_put_u32(done + 8, (uint32_t)total);
    fr_put_u32(done + 12, (uint32_t)(total >> 32));
    fr_put_u16(done + 16, d->job.row0);
    fr_put_u16(done + 18, d->job.count);
    sp[0] = ram_slice(done, sizeof done);
    str_slices(sp + 1, &len, d->port->tick_unit);
    return send_frame(d, FR_MSG_DONE, sp, 3);
}

/* Checks the request and copies it to d->job (reading CREDIT frames reuses
 * the receive buffer); 0, or what sending the ERROR returned. */
FR_WARN_UNUSED FR_NOINLINE static int start_render(fr_device *d, const uint8_t *b, size_t n, uint8_t seq,
                                    bool *ok)
{
    fr_render_job *job = &d->job;
    size_t mask_bytes;
    *ok = false;
    if (n < FR_RENDER_FIXED) return send_error(d, FR_ERR_INVAL, FR_MSG_RENDER, -1, FR_STR("render"));
    if (!d->ready) return send_error(d, FR_ERR_NOSCENE, FR_MSG_RENDER, -1, FR_STR("scene"));
    job->row0 = fr_get_u16(b);
    job->count = fr_get_u16(b + 2);
    job->format = b[4];
    job->compress = b[5];
    job->window = b[6];
    job->seq = seq;
    job->sent = job->consumed = 0;
    if (job->format != FR_PIX_RGB888 && job->format != FR_PIX_RGB565)
        return send_error(d, FR_ERR_NOTSUP, FR_MSG_RENDER, -1, FR_STR("format"));
    if (job->compress != FR_COMP_NONE && job->compress != FR_COMP_RLE)
        return send_error(d, FR_ERR_NOTSUP, FR_MSG_RENDER, -1, FR_STR("compress"));
    if (job->window == 0) return send_error(d, FR_ERR_RANGE, FR_MSG_RENDER, -1, FR_STR("window"));
    if (job->count == 0 || (uint32_t)job->row0 + job->count > d->scene->height)
        return send_error(d, FR_ERR_RANGE, FR_MSG_RENDER, -1, FR_STR("rows"));
    mask_bytes = n - FR_RENDER_FIXED;
    job->masked = mask_bytes != 0;
    if (job->masked) {
        if (mask_bytes != ((size_t)job->count + 7) / 8)
            return send_error(d, FR_ERR_INVAL, FR_MSG_RENDER, -1, FR_STR("mask"));
        if (mask_bytes > sizeof d->mask)
            return send_error(d, FR_ERR_TOOBIG, FR_MSG_RENDER, -1, FR_STR("mask"));
        memcpy(d->mask, b + FR_RENDER_FIXED, mask_bytes);
    }
    *ok = true;
    return 0;
}

/* Rows rendered and sent under credit. Its state is in d->job, not in
 * locals: this frame is on the stack under fr_render_row, the deepest path. */
FR_WARN_UNUSED FR_NOINLINE static int do_render(fr_device *d, const uint8_t *b, size_t n, uint8_t seq)
{
    fr_render_job *job = &d->job;
    bool ok;
    int err = start_render(d, b, n, seq, &ok);
    if (!ok) return err;
    job->busy = 0;
    job->start = d->port->ticks(d->port->ctx);
    for (job->k = 0; job->k < job->count; job->k++) {
        uint16_t j = (uint16_t)(job->row0 + job->k);
        if (!wanted(d, job->k)) continue;
        /* render row j before waiting: the port may still be sending the
         * previous line while this one is computed */
        job->busy -= d->port->ticks(d->port->ctx);
        err = fr_render_row(d->renderer, j, d->line + FR_RLE_SLACK(d->scene->width));
        job->busy += d->port->ticks(d->port->ctx);
        if (err != FR_OK) return send_error(d, err, FR_MSG_RENDER, j, FR_STR("row"));
        err = take_input(d, false);
        if (err == 0) err = take_input(d, true);
        if (err != 0) return err < 0 ? err : 0;   /* stopped by a new request */
        err = send_line(d, j);
        if (err < 0) return err;
        job->sent++;
    }
    return send_done(d, job->busy, d->port->ticks(d->port->ctx) - job->start);
}

/* A SCENE_SPHERES chunk the device already has (its ACK, or the ERROR that
 * ended the upload, was lost and the host asks again, perhaps in smaller
 * chunks): answer with where the upload stands. */
static bool is_repeat(const fr_device *d, const uint8_t *b, size_t n)
{
    uint32_t first, count;
    if (n < 2 + FR_SPHERE_BYTES || (n - 2) % FR_SPHERE_BYTES != 0) return false;
    first = fr_get_u16(b);
    count = (uint32_t)((n - 2) / FR_SPHERE_BYTES);
    return first < d->spheres_received && first + count <= d->spheres_received;
}

int fr_device_handle(fr_device *d, uint8_t *f, size_t n)
{
    uint8_t type;
    const uint8_t *body;
    size_t blen;
    const char *bad = FR_STR("?");
    int err, index = -1;
    if (n < FR_FRAME_OVERHEAD) return FR_ERR_PROTO;
    if (!crc_ok(f, n))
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
        d->scene_err = FR_OK;
        err = fr_scene_decode_header(d->scene, body, blen, &bad);
        if (err != FR_OK) return send_error(d, err, type, -1, bad);
        d->have_header = true;
        if (d->scene->nspheres == 0) goto complete;
        return send_ack(d, type, 0);
    case FR_MSG_SCENE_SPHERES:
        if (!d->have_header)
            return send_error(d, FR_ERR_BUSY, type, -1, FR_STR("header"));
        if (is_repeat(d, body, blen)) {
            if (d->scene_err != FR_OK)
                return send_error(d, d->scene_err, type, d->scene_err_index,
                                  d->scene_err_what);
            return send_ack(d, type, d->spheres_received);
        }
        err = fr_scene_decode_spheres(d->scene, &d->spheres_received, body, blen, &bad);
        if (err != FR_OK) return send_error(d, err, type, -1, bad);
        if (d->spheres_received < d->scene->nspheres)
            return send_ack(d, type, d->spheres_received);
        goto complete;
    case FR_MSG_RENDER:
        return do_render(d, body, blen, f[1]);
    case FR_MSG_CREDIT:
        return FR_OK;   /* for a render that has ended: nothing to do */
    default:
        return send_error(d, FR_ERR_PROTO, type, -1, FR_STR("type"));
    }
complete:
    err = fr_scene_check(d->scene, &bad, &index);
    if (err == FR_OK) err = fr_render_begin(d->renderer, d->scene);
    if (err != FR_OK) {
        d->scene_err = err;
        d->scene_err_index = index;
        d->scene_err_what = bad;
        return send_error(d, err, type, index, bad);
    }
    d->ready = true;
    return send_ack(d, type, d->spheres_received);
}

int fr_device_feed(fr_device *d, uint8_t byte)
{
    int err, n = fr_cobs_rx_byte(&d->rx, byte);
    if (n <= 0) return n;
    err = fr_device_handle(d, d->rx.buf, (size_t)n);
    /* a request that arrived during a render and stopped it */
    while (err >= 0 && d->pending > 0) {
        size_t p = d->pending;
        d->pending = 0;
        err = fr_device_handle(d, d->rx.buf, p);
    }
    return err;
}

int fr_device_run(fr_device *d)
{
    const uint8_t delim = 0;
    int err = d->port->write(d->port->ctx, &delim, 1);
    if (err == 0) err = hello(d, 1);
    if (err < 0) return err;   /* the link failed (a reset, on the host build) */
    for (;;) {
        int c = d->port->getc(d->port->ctx);
        if (c < 0) return c;
        err = fr_device_feed(d, (uint8_t)c);
        if (err == FR_ERR_IO) return err;
    }
}
