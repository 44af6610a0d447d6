/* fr_pixels.h - how one rendered RGB888 line goes on the wire: pixel format
 * (RGB888 or RGB565) and per-line compression (none or RLE), as defined in
 * docs/protocol.md. Works in place on the port's line buffer and streams the
 * coded bytes through a callback, so it needs no buffer of its own. */
#ifndef FR_PIXELS_H
#define FR_PIXELS_H
#include "../core/fr_util.h"

/* Converts width RGB888 triples at line to RGB565 (u16 little-endian) in
 * place; returns the bytes per pixel of the result (2). Forward in-place is
 * safe: pixel i is read from 3i..3i+2 before 2i..2i+1 is written. */
size_t fr_pixels_to_rgb565(uint8_t *line, uint16_t width);

typedef void (*fr_emit_fn)(void *ctx, const uint8_t *p, size_t n);

/* Emits width pixels of bpp bytes as RLE packets: a header byte h, then for
 * h < 0x80 a literal of h+1 pixels, for h >= 0x80 one pixel repeated
 * (h & 0x7F) + 1 times. Runs of 2 or more identical pixels become runs. */
void fr_pixels_rle(const uint8_t *px, uint16_t width, size_t bpp, fr_emit_fn emit,
                   void *ctx);

#endif
