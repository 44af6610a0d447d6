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

static void flush_block(fr_cobs_tx *tx)
{
    int e;
    tx->block[0] = tx->len;
    tx->after_full = tx->len == 0xFF;
    if (tx->err == 0) {
        e = tx->write(tx->ctx, tx->block, tx->len);
        if (e < 0) tx->err = e;
    }
    tx->len = 1;
}

void fr_cobs_tx_begin(fr_cobs_tx *tx, fr_write_fn write, void *ctx)
{
    tx->write = write;
    tx->ctx = ctx;
    tx->len = 1;
    tx->err = 0;
    tx->after_full = false;
}

void fr_cobs_tx_bytes(fr_cobs_tx *tx, const uint8_t *p, size_t n)
{
    while (n--) {
        uint8_t b = *p++;
        if (b == 0) {
            flush_block(tx);
        } else {
            tx->block[tx->len++] = b;
            if (tx->len == 0xFF) flush_block(tx);
        }
    }
}

int fr_cobs_tx_end(fr_cobs_tx *tx)
{
    static const uint8_t delim = 0;
    int e;
    /* a frame ending right after a full block needs no empty final block
     * (the canonical encoding, as the host's cobs package produces) */
    if (!(tx->len == 1 && tx->after_full)) flush_block(tx);
    if (tx->err == 0) {
        e = tx->write(tx->ctx, &delim, 1);
        if (e < 0) tx->err = e;
    }
    return tx->err;
}
