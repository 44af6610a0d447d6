#include "fr_cobs.h"
#include "../core/fr_err.h"

void fr_cobs_rx_init(fr_cobs_rx *rx, uint8_t *buf, size_t size)
{
    rx->buf = buf;
    rx->size = size;
    rx->len = 0;
    rx->overflow = false;
}

int fr_cobs_decode(uint8_t *buf, size_t n)
{
    size_t in = 0, out = 0;
    while (in < n) {
        uint8_t code = buf[in++];
        uint8_t k;
        if (code == 0) return FR_ERR_PROTO;
        if ((size_t)(code - 1) > n - in) return FR_ERR_PROTO;
        for (k = 1; k < code; k++) buf[out++] = buf[in++];
        if (code != 0xFF && in < n) buf[out++] = 0;
    }
    return (int)out;
}

int fr_cobs_rx_byte(fr_cobs_rx *rx, uint8_t byte)
{
    if (byte != 0) {
        if (rx->overflow) return 0;
        if (rx->len >= rx->size) {
            rx->overflow = true;
            rx->len = 0;
            return 0;
        }
        rx->buf[rx->len++] = byte;
        return 0;
    }
    /* delimiter: a frame ends here, whatever came before */
    if (rx->overflow) {
        rx->overflow = false;
        return FR_ERR_TOOBIG;
    }
    {
        size_t n = rx->len;
        rx->len = 0;
        if (n == 0) return 0;              /* empty frame: idle delimiter */
        return fr_cobs_decode(rx->buf, n);
    }
}

/* --- encoding in place, from a list of slices ------------------------------- */

/* a position in the slice list: slice s, byte off of it; at the end when
 * left == 0 (always normalised past exhausted slices) */
typedef struct {
    const fr_slice *s;
    size_t left;
    size_t off;
} slice_pos;

static void normalise(slice_pos *c)
{
    while (c->left > 0 && c->off == c->s->n) {
        c->s++;
        c->left--;
        c->off = 0;
    }
}

static uint8_t byte_at(const slice_pos *c)
{
    return c->s->rom ? FR_ROM_READ_U8(c->s->p + c->off) : c->s->p[c->off];
}

/* how many non-zero bytes follow c, at most 254 */
static size_t run_length(slice_pos c)
{
    size_t n = 0;
    for (;;) {
        normalise(&c);
        if (c.left == 0) return n;
        for (; c.off < c.s->n; c.off++, n++)
            if (n == 254 || byte_at(&c) == 0) return n;
    }
}

/* writes the next n bytes after c (none of them zero) and moves c past them */
FR_WARN_UNUSED static int put_bytes(fr_write_fn write, void *ctx, slice_pos *c, size_t n)
{
    while (n > 0) {
        size_t k;
        int e;
        normalise(c);
        k = c->s->n - c->off;
        if (k > n) k = n;
        if (c->s->rom) {
            uint8_t tmp[16];
            size_t i, m = k < sizeof tmp ? k : sizeof tmp;
            for (i = 0; i < m; i++) tmp[i] = FR_ROM_READ_U8(c->s->p + c->off + i);
            k = m;
            e = write(ctx, tmp, k);
        } else {
            e = write(ctx, c->s->p + c->off, k);
        }
        if (e < 0) return e;
        c->off += k;
        n -= k;
    }
    return 0;
}

int fr_cobs_send(fr_write_fn write, void *ctx, const fr_slice *slices, size_t count)
{
    const uint8_t delim = 0;
    slice_pos c;
    int e;
    c.s = slices;
    c.left = count;
    c.off = 0;
    for (;;) {
        /* a block: its code byte, then the non-zero bytes up to the next zero
         * (which the code byte stands for) or 254 of them (code 0xFF: no zero) */
        size_t n = run_length(c);
        uint8_t code = (uint8_t)(n + 1);
        e = write(ctx, &code, 1);
        if (e == 0) e = put_bytes(write, ctx, &c, n);
        if (e < 0) return e;
        normalise(&c);
        if (c.left == 0) break;   /* a frame ending after a full block needs no empty one */
        if (n < 254) {             /* step over the zero; a zero last still gets its block */
            c.off++;
        }
    }
    return write(ctx, &delim, 1);
}
