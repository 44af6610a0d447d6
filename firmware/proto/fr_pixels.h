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

/* RLE packets: a header byte h, then for h < 0x80 a literal of h+1 pixels,
 * for h >= 0x80 one pixel repeated (h & 0x7F) + 1 times. Runs of 2 or more
 * identical pixels become runs; a packet holds at most 128 pixels.
 *
 * Coded in place: the pixels lie FR_RLE_SLACK(width) bytes into a buffer and
 * the packets are written from its start. Only a literal's header makes the
 * code outgrow the pixels, and every literal but one cut at 128 pixels is
 * followed by a run, which saves at least a byte (bpp >= 2); so the write
 * position never passes a pixel not yet read, and the code fits in
 * FR_RLE_SLACK(width) + bpp * width bytes. */
#define FR_RLE_SLACK(width) ((size_t)(width) / 128u + 1u)

/* Codes the width pixels of bpp (2 or 3) bytes at buf + FR_RLE_SLACK(width)
 * into buf; returns the length of the code. */
size_t fr_pixels_rle(uint8_t *buf, uint16_t width, size_t bpp);

#endif
