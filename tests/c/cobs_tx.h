/* cobs_tx.h - a streaming COBS encoder for the tests and fuzzers: bytes as
 * they come, through one 255-byte block. It gives the same canonical bytes as
 * the device's fr_cobs_send (firmware/proto/fr_cobs.c), which the tests check;
 * the device itself has no RAM for the block. */
#ifndef COBS_TX_H
#define COBS_TX_H
#include "../../firmware/proto/fr_cobs.h"

typedef struct {
    uint8_t block[255];  /* block[0] is the code byte */
    uint8_t len;         /* bytes in block, code included */
    bool after_full;     /* last block flushed was a full 0xFF block */
    fr_write_fn write;
    void *ctx;
    int err;             /* first write error, sticky */
} fr_cobs_tx;

static inline void cobs_tx_flush(fr_cobs_tx *tx)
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

static inline void fr_cobs_tx_begin(fr_cobs_tx *tx, fr_write_fn write, void *ctx)
{
    tx->write = write;
    tx->ctx = ctx;
    tx->len = 1;
    tx->err = 0;
    tx->after_full = false;
}

static inline void fr_cobs_tx_bytes(fr_cobs_tx *tx, const uint8_t *p, size_t n)
{
    while (n--) {
        uint8_t b = *p++;
        if (b == 0) {
            cobs_tx_flush(tx);
        } else {
            tx->block[tx->len++] = b;
            if (tx->len == 0xFF) cobs_tx_flush(tx);
        }
    }
}

FR_WARN_UNUSED static inline int fr_cobs_tx_end(fr_cobs_tx *tx)
{
    const uint8_t delim = 0;
    int e;
    /* a frame ending right after a full block needs no empty final block
     * (the canonical encoding, as the host's cobs package produces) */
    if (!(tx->len == 1 && tx->after_full)) cobs_tx_flush(tx);
    if (tx->err == 0) {
        e = tx->write(tx->ctx, &delim, 1);
        if (e < 0) tx->err = e;
    }
    return tx->err;
}

#endif
