#include "fr_cull.h"

static const fr_box full_box = {FR_BOX_MIN, FR_BOX_MAX, FR_BOX_MIN, FR_BOX_MAX};

static int16_t clamp_px(int64_t v)
{
    if (v < FR_BOX_MIN) return FR_BOX_MIN;
    if (v > FR_BOX_MAX) return FR_BOX_MAX;
    return (int16_t)v;
}

/* pixel coordinate of e + (x - e) * ez / (ez - z), 0 <= z < ez, rounded down
 * (*lo) and up (*hi) and widened by one pixel; coordinate-format inputs. One
 * division gives both roundings, and the remainder comes from a multiply: on
 * a core without a 64-bit divide (AVR, Cortex-M0) the divisions were most of
 * what culling cost, and avr-gcc does not merge a / b with a % b. */
static void project(int64_t e, int64_t x, int64_t ez, int64_t z, int64_t *lo, int64_t *hi)
{
    int64_t den = (ez - z) * FR_COORD_ONE;
    int64_t num = e * (ez - z) + (x - e) * ez;   /* = pixel * one * (ez - z) */
    int64_t q = num / den, r = num - q * den;    /* q rounded towards 0 */
    if (r < 0) q--;                              /* floor (den > 0) */
    *lo = q - 1;
    *hi = q + (r != 0 ? 1 : 0) + 1;
}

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
            int64_t lo, hi;
            project(eye[0], px, eye[2], z, &lo, &hi);
            if (lo < x0) x0 = lo;
            if (hi > x1) x1 = hi;
            project(eye[1], py, eye[2], z, &lo, &hi);
            if (lo < y0) y0 = lo;
            if (hi > y1) y1 = hi;
        }
    }
    b.x0 = clamp_px(x0); b.x1 = clamp_px(x1);
    b.y0 = clamp_px(y0); b.y1 = clamp_px(y1);
    return b;
#endif
}

bool fr_cull_point(const int32_t eye[3], const int64_t p[3], fr_box *out)
{
    int64_t lo, hi;
    if (p[2] >= eye[2] || p[2] < 0) return false;
    project(eye[0], p[0], eye[2], p[2], &lo, &hi);
    out->x0 = clamp_px(lo);
    out->x1 = clamp_px(hi);
    project(eye[1], p[1], eye[2], p[2], &lo, &hi);
    out->y0 = clamp_px(lo);
    out->y1 = clamp_px(hi);
    return true;
}
