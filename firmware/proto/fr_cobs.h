/* fr_cobs.h - COBS framing with a 0x00 delimiter, both directions streaming.
 *
 * Decoding accumulates one encoded frame in a caller buffer and decodes it in
 * place at the delimiter; an over-long frame is dropped whole and the decoder
 * resynchronises at the next delimiter.
 *
 * fr_cobs_send encodes a frame straight from where its pieces already are (a
 * list of slices: header fields, the line buffer, the CRC): it looks ahead for
 * the next zero instead of holding a block back, so it needs no buffer at all,
 * which is what a 2 KB board cannot spare. (The tests' streaming encoder, which
 * gives the same canonical bytes, is tests/c/cobs_tx.h.) */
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

/* One piece of a frame: n bytes at p, in RAM, or (rom) in FR_ROM, read
 * through FR_ROM_READ_U8 (fr_util.h). */
typedef struct {
    const uint8_t *p;
    size_t n;
    bool rom;
} fr_slice;

/* Sends the bytes of slices[0..count), in order, as one canonically COBS-coded
 * frame and its 0x00 delimiter through write: RAM slices are written where they
 * are, in runs between zeros, ROM slices through a few bytes of stack. Stops at
 * the first write error and returns it; 0 when all was sent. */
FR_WARN_UNUSED int fr_cobs_send(fr_write_fn write, void *ctx, const fr_slice *slices,
                                size_t count);

#endif
