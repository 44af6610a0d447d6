#include "fr_cull.h"

static const fr_box full_box = {FR_BOX_MIN, FR_BOX_MAX, FR_BOX_MIN, FR_BOX_MAX};

#ifndef FR_NO_CULLING
/* floor and ceiling of a / b for b > 0, any sign of a */
static int64_t div_floor(int64_t a, int64_t b)
{
    int64_t q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}

static int64_t div_ceil(int64_t a, int64_t b)
{
    int64_t q = a / b;
    return (a % b != 0 && a > 0) ? q + 1 : q;
}

static int16_t clamp_px(int64_t v)
{
    if (v < FR_BOX_MIN) return FR_BOX_MIN;
    if (v > FR_BOX_MAX) return FR_BOX_MAX;
    return (int16_t)v;
}

/* pixel coordinate of e + (x - e) * ez / (ez - z), rounded
 * down (lo) or up (hi) and widened by one pixel; coordinate-format inputs */
static int64_t project(int64_t e, int64_t x, int64_t ez, int64_t z, bool hi)
{
    int64_t den = (ez - z) * FR_COORD_ONE;
    /* = pixel * one * (ez - z); |e|, ez - z, |x - e| < 2^30: 32-bit factors */
    int64_t num = fr_smul32((int32_t)e, (int32_t)(ez - z)) + fr_smul32((int32_t)(x - e), (int32_t)ez);
    return hi ? div_ceil(num, den) + 1 : div_floor(num, den) - 1;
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
    int64_t x0 = INT64_MAX, x1 = INT64_MIN, y0 = INT64_MAX, y1 = INT64_MIN;
    int zi, s;
    if (zhi < 0) {            /* wholly behind the plane: no segment reaches it */
        b.x0 = 1; b.x1 = 0; b.y0 = 1; b.y1 = 0;
        return b;
    }
    if (zhi >= eye[2]) return full_box;   /* reaches the eye's height: unbounded */
    if (zlo < 0) zlo = 0;
    for (zi = 0; zi < 2; zi++) {
        int64_t z = zi ? zhi : zlo;
        for (s = -1; s <= 1; s += 2) {
            int64_t px = (int64_t)c[0] + s * (int64_t)radius;
            int64_t py = (int64_t)c[1] + s * (int64_t)radius;
            int64_t v;
            v = project(eye[0], px, eye[2], z, false); if (v < x0) x0 = v;
            v = project(eye[0], px, eye[2], z, true);  if (v > x1) x1 = v;
            v = project(eye[1], py, eye[2], z, false); if (v < y0) y0 = v;
            v = project(eye[1], py, eye[2], z, true);  if (v > y1) y1 = v;
        }
    }
    b.x0 = clamp_px(x0); b.x1 = clamp_px(x1);
    b.y0 = clamp_px(y0); b.y1 = clamp_px(y1);
    return b;
#endif
}
