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

size_t fr_pixels_rle(uint8_t *buf, uint16_t width, size_t bpp)
{
    const uint8_t *px = buf + FR_RLE_SLACK(width);
    size_t i = 0, n = width, out = 0;
    while (i < n) {
        size_t j = i + 1;
        while (j < n && j - i < 128 && same(px, bpp, i, j)) j++;
        if (j - i >= 2) {             /* a run of j - i copies */
            /* the pixel first: the header may cover its first byte (the
             * copy ends within the run's second pixel, already compared) */
            FR_ASSERT(buf + out + 1 + bpp <= px + j * bpp);
            memmove(buf + out + 1, px + i * bpp, bpp);
            buf[out] = (uint8_t)(0x80 | (j - i - 1));
            out += 1 + bpp;
            i = j;
            continue;
        }
        /* a literal: up to the next pair of equal pixels, at most 128 */
        j = i + 1;
        while (j < n && j - i < 128 && !(j + 1 < n && same(px, bpp, j, j + 1))) j++;
        /* moved down by at least one byte (fr_pixels.h): the header goes
         * where no pixel is left to read */
        FR_ASSERT(buf + out + 1 <= px + i * bpp);
        memmove(buf + out + 1, px + i * bpp, (j - i) * bpp);
        buf[out] = (uint8_t)(j - i - 1);
        out += 1 + (j - i) * bpp;
        i = j;
    }
    return out;
}
