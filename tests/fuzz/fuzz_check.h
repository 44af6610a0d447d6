/* fuzz_check.h - what both harnesses share: a device wired to a memory port
 * and a check of every frame the device sends. A failed invariant aborts, so
 * libFuzzer (or the standalone replay) reports it with the input. */
#ifndef FUZZ_CHECK_H
#define FUZZ_CHECK_H
#include <stdio.h>
#include <stdlib.h>
#include "../../firmware/proto/fr_crc32.h"
#include "../../firmware/proto/fr_device.h"
#include "../../firmware/proto/fr_wire.h"
#include "../c/cobs_tx.h"

#define FUZZ_REQUIRE(cond, what)                                              \
    do {                                                                      \
        if (!(cond)) {                                                        \
            fprintf(stderr, "invariant broken: %s (%s:%d)\n", what, __FILE__, \
                    __LINE__);                                                \
            abort();                                                          \
        }                                                                     \
    } while (0)

/* the device on the harness's buffers (arrays), as a port starts it */
#define FUZZ_DEVICE_INIT(dev, port, rx, line, scene, renderer, poll)          \
    do {                                                                      \
        fr_device_config cfg_ = FR_DEVICE_CONFIG(port, rx, line, scene, renderer, poll); \
        FUZZ_REQUIRE(fr_device_init(dev, &cfg_) == FR_OK, "the device starts"); \
    } while (0)

/* the last frame the device sent, decoded, and how many it sent */
typedef struct {
    uint8_t enc[4 * FR_MAX_WIDTH + 512];
    size_t len;
    uint8_t last[4 * FR_MAX_WIDTH + 512];
    int last_len;
    unsigned frames;
    void (*on_frame)(const uint8_t *f, int n);   /* optional, every frame */
    const uint8_t *in;     /* what getc/poll hand the device */
    size_t in_len, in_pos;
} fuzz_port;

/* Every frame out must be canonical COBS with a valid CRC: the device never
 * sends a damaged frame, whatever it was fed. */
static int fuzz_write(void *ctx, const uint8_t *p, size_t n)
{
    fuzz_port *f = ctx;
    size_t i;
    for (i = 0; i < n; i++) {
        if (p[i] != 0) {
            FUZZ_REQUIRE(f->len < sizeof f->enc, "device frame longer than its line allows");
            f->enc[f->len++] = p[i];
            continue;
        }
        if (f->len == 0) continue;   /* the lone delimiter at boot */
        memcpy(f->last, f->enc, f->len);
        f->last_len = fr_cobs_decode(f->last, f->len);
        FUZZ_REQUIRE(f->last_len >= FR_FRAME_OVERHEAD, "device sent a malformed frame");
        FUZZ_REQUIRE(FR_CRC32_FINAL(fr_crc32_update(FR_CRC32_INIT, f->last,
                                                    (size_t)f->last_len - 4)) ==
                         fr_get_u32(f->last + f->last_len - 4),
                     "device sent a frame with a bad CRC");
        f->frames++;
        f->len = 0;
        if (f->on_frame) f->on_frame(f->last, f->last_len);
    }
    return 0;
}

static int fuzz_getc(void *ctx)
{
    fuzz_port *f = ctx;
    return f->in_pos < f->in_len ? f->in[f->in_pos++] : FR_ERR_IO;
}

/* between lines, every other poll takes a byte: both paths get exercised */
static int fuzz_poll(void *ctx)
{
    fuzz_port *f = ctx;
    static unsigned flip;
    if ((++flip & 1) || f->in_pos >= f->in_len) return -1;
    return f->in[f->in_pos++];
}

static uint64_t fuzz_ticks(void *ctx)
{
    (void)ctx;
    return 0;
}

typedef struct {
    uint8_t buf[FR_RX_MAX * 2 + 16];
    size_t len;
} fuzz_mem;

static int mem_write(void *ctx, const uint8_t *p, size_t n)
{
    fuzz_mem *m = ctx;
    if (m->len + n > sizeof m->buf) return FR_ERR_IO;
    memcpy(m->buf + m->len, p, n);
    m->len += n;
    return 0;
}

/* Feeds a well-formed frame (type, seq, body, crc) byte by byte; returns the
 * last fr_device_feed result. */
static int fuzz_send(fr_device *d, uint8_t type, uint8_t seq, const uint8_t *body, size_t n)
{
    static fuzz_mem m;
    fr_cobs_tx tx;
    uint8_t head[2], crc[4];
    size_t i;
    int err = 0;
    head[0] = type;
    head[1] = seq;
    fr_put_u32(crc, FR_CRC32_FINAL(fr_crc32_update(fr_crc32_update(FR_CRC32_INIT, head, 2),
                                                   body, n)));
    m.len = 0;
    fr_cobs_tx_begin(&tx, mem_write, &m);
    fr_cobs_tx_bytes(&tx, head, 2);
    fr_cobs_tx_bytes(&tx, body, n);
    fr_cobs_tx_bytes(&tx, crc, 4);
    if (fr_cobs_tx_end(&tx) != 0) return FR_ERR_TOOBIG;
    for (i = 0; i < m.len; i++) {
        err = fr_device_feed(d, m.buf[i]);
        if (err == FR_ERR_IO) break;
    }
    return err;
}

#endif
