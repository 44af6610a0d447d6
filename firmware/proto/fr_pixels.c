#include "fr_pixels.h"

size_t fr_pixels_to_rgb565(uint8_t *line, uint16_t width)
{
    uint16_t i;
    for (i = 0; i < width; i++) {
        uint8_t r = line[3 * (size_t)i], g = line[3 * (size_t)i + 1],
                b = line[3 * (size_t)i + 2];
        uint16_t v = (uint16_t)(((r >> 3) << 11) | ((g >> 2) << 5) | (b >> 3));
        line[2 * (size_t)i] = (uint8_t)v;
        line[2 * (size_t)i + 1] = (uint8_t)(v >> 8);
    }
    return 2;
}

static bool same(const uint8_t *px, size_t bpp, size_t a, size_t b)
{
    return memcmp(px + a * bpp, px + b * bpp, bpp) == 0;
}

void fr_pixels_rle(const uint8_t *px, uint16_t width, size_t bpp, fr_emit_fn emit,
                   void *ctx)
{
    size_t i = 0, n = width;
    while (i < n) {
        size_t j = i + 1;
        uint8_t h;
        while (j < n && j - i < 128 && same(px, bpp, i, j)) j++;
        if (j - i >= 2) {             /* a run of j - i copies */
            h = (uint8_t)(0x80 | (j - i - 1));
            emit(ctx, &h, 1);
            emit(ctx, px + i * bpp, bpp);
            i = j;
            continue;
        }
        /* a literal: up to the next pair of equal pixels, at most 128 */
        j = i + 1;
        while (j < n && j - i < 128 && !(j + 1 < n && same(px, bpp, j, j + 1))) j++;
        h = (uint8_t)(j - i - 1);
        emit(ctx, &h, 1);
        emit(ctx, px + i * bpp, (j - i) * bpp);
        i = j;
    }
}
