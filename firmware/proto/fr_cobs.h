/* fr_cobs.h - COBS framing with a 0x00 delimiter, both directions streaming.
 *
 * Decoding accumulates one encoded frame in a caller buffer and decodes it in
 * place at the delimiter; an over-long frame is dropped whole and the decoder
 * resynchronises at the next delimiter. Encoding needs one 255-byte block, so
 * a 12 KB line leaves the device without ever being buffered whole. */
#ifndef FR_COBS_H
#define FR_COBS_H
#include <stdint.h>
#include <stddef.h>
#include "../core/fr_util.h"

typedef struct {
    uint8_t *buf;      /* caller's buffer, holds one encoded frame */
    size_t size;
    size_t len;
    bool overflow;     /* dropping bytes until the next delimiter */
} fr_cobs_rx;

void fr_cobs_rx_init(fr_cobs_rx *rx, uint8_t *buf, size_t size);

/* Feeds one byte. Returns 0 while a frame is incomplete, the decoded length
 * (> 0) when a frame ended (its bytes are at rx->buf), or a negative fr_err
 * for a frame that was too long or malformed (already discarded). */
FR_WARN_UNUSED int fr_cobs_rx_byte(fr_cobs_rx *rx, uint8_t byte);

/* Decodes n encoded bytes (no delimiter) in place; returns the decoded
 * length or FR_ERR_PROTO. Never writes past buf[n-1]. */
FR_WARN_UNUSED int fr_cobs_decode(uint8_t *buf, size_t n);

typedef int (*fr_write_fn)(void *ctx, const uint8_t *buf, size_t n);

typedef struct {
    uint8_t block[255];  /* block[0] is the code byte */
    uint8_t len;         /* bytes in block, code included */
    bool after_full;     /* last block flushed was a full 0xFF block */
    fr_write_fn write;
    void *ctx;
    int err;             /* first write error, sticky */
} fr_cobs_tx;

void fr_cobs_tx_begin(fr_cobs_tx *tx, fr_write_fn write, void *ctx);
void fr_cobs_tx_bytes(fr_cobs_tx *tx, const uint8_t *p, size_t n);
/* Flushes the last block and the delimiter; returns 0 or the write error. */
FR_WARN_UNUSED int fr_cobs_tx_end(fr_cobs_tx *tx);

#endif
