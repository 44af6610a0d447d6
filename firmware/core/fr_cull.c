#include "fr_cull.h"

static const fr_box full_box = {FR_BOX_MIN, FR_BOX_MAX, FR_BOX_MIN, FR_BOX_MAX};

#ifndef FR_NO_CULLING
static int16_t clamp_px(int64_t v)
{
    if (v < FR_BOX_MIN) return FR_BOX_MIN;
    if (v > FR_BOX_MAX) return FR_BOX_MAX;
    return (int16_t)v;
}

/* Pixel coordinate of e + (x - e) * ez / (ez - z), 0 <= z < ez, rounded down
 * into *lo and up into *hi, each widened by one pixel; coordinate-format
 * inputs. One division gives both roundings (its remainder from a multiply):
 * on an 8-bit core each 64-bit division call site costs code as well. */
static void project(int64_t e, int64_t x, int64_t ez, int64_t z, int64_t *lo, int64_t *hi)
{
    int64_t den = (ez - z) * FR_COORD_ONE;
    /* = pixel * one * (ez - z); |e|, ez - z, |x - e| < 2^30: 32-bit factors */
    int64_t num = fr_smul32((int32_t)e, (int32_t)(ez - z)) + fr_smul32((int32_t)(x - e), (int32_t)ez);
    int64_t q = num / den, r = num - q * den;   /* q rounded towards zero */
    if (r < 0) q--;                             /* floor (den > 0) */
    *lo = q - 1;
    *hi = q + (r != 0 ? 1 : 0) + 1;
}
#endif

fr_box fr_cull_sphere(const int32_t eye[3], const int32_t c[3], int32_t radius)
{
#ifdef FR_NO_CULLING
    (void)eye; (void)c; (void)radius;
    return full_box;
#else
    fr_box b;
    int64_t zlo = (int64_t)c[2] - radius, zhi = (int64_t)c[2] + radius;
    int64_t lo[2], hi[2];
    int k;
    if (zhi < 0) {            /* wholly behind the plane: no segment reaches it */
        b.x0 = 1; b.x1 = 0; b.y0 = 1; b.y1 = 0;
        return b;
    }
    if (zhi >= eye[2]) return full_box;   /* reaches the eye's height: unbounded */
    if (zlo < 0) zlo = 0;
    lo[0] = lo[1] = INT64_MAX;   /* assigned, not initialised: no copy in .data on AVR */
    hi[0] = hi[1] = INT64_MIN;
    /* the bounding box's corners at both heights, per axis: k = (z, side, axis) */
    for (k = 0; k < 8; k++) {
        int a = k & 1;
        int64_t p = (int64_t)c[a] + ((k & 2) ? (int64_t)radius : -(int64_t)radius), v0, v1;
        project(eye[a], p, eye[2], (k & 4) ? zhi : zlo, &v0, &v1);
        if (v0 < lo[a]) lo[a] = v0;
        if (v1 > hi[a]) hi[a] = v1;
    }
    b.x0 = clamp_px(lo[0]); b.x1 = clamp_px(hi[0]);
    b.y0 = clamp_px(lo[1]); b.y1 = clamp_px(hi[1]);
    return b;
#endif
}
