#include "fr_cull.h"

static const fr_box full_box = {FR_BOX_MIN, FR_BOX_MAX, FR_BOX_MIN, FR_BOX_MAX};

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
    int64_t num = e * (ez - z) + (x - e) * ez;   /* = pixel * one * (ez - z) */
    return hi ? div_ceil(num, den) + 1 : div_floor(num, den) - 1;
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

/* project's floor - 1 and ceiling + 1 together, clamped, from one division:
 * the remainder comes from a multiply (avr-gcc does not merge a / b with
 * a % b into one call, as the Cortex-M compilers do). */
static void project_range(int64_t e, int64_t x, int64_t ez, int64_t z, int16_t *lo, int16_t *hi)
{
    int64_t den = (ez - z) * FR_COORD_ONE;
    int64_t num = e * (ez - z) + (x - e) * ez;
    int64_t q = num / den, r = num - q * den;    /* q rounded towards 0 */
    if (r < 0) q--;                              /* floor (den > 0) */
    *lo = clamp_px(q - 1);
    *hi = clamp_px(q + (r != 0 ? 1 : 0) + 1);
}

/* A port whose compiler divides a / b and a % b with two calls (avr-gcc)
 * sets FR_CULL_ONE_DIVISION: fr_cull_point then gets both roundings from one
 * division. Measured on uno4: 5% fewer cycles on the ATmega328P; on the
 * Cortex-M (one __aeabi_ldivmod for the pair) 0.8% more instructions. */
#ifndef FR_CULL_ONE_DIVISION
#define FR_CULL_ONE_DIVISION 0
#endif

bool fr_cull_point(const int32_t eye[3], const int64_t p[3], fr_box *out)
{
    if (p[2] >= eye[2] || p[2] < 0) return false;
#if FR_CULL_ONE_DIVISION
    project_range(eye[0], p[0], eye[2], p[2], &out->x0, &out->x1);
    project_range(eye[1], p[1], eye[2], p[2], &out->y0, &out->y1);
#else
    out->x0 = clamp_px(project(eye[0], p[0], eye[2], p[2], false));
    out->x1 = clamp_px(project(eye[0], p[0], eye[2], p[2], true));
    out->y0 = clamp_px(project(eye[1], p[1], eye[2], p[2], false));
    out->y1 = clamp_px(project(eye[1], p[1], eye[2], p[2], true));
#endif
    return true;
}

bool fr_cull_box(const int32_t eye[3], const int64_t lo[3], const int64_t hi[3], fr_box *out)
{
    int64_t za = lo[2] < hi[2] ? lo[2] : hi[2], zb = lo[2] < hi[2] ? hi[2] : lo[2];
    int16_t unused;
    int k;
    if (za < 0 || zb >= eye[2]) return false;
    /* A corner projects to e + (x - e) ez / (ez - z): increasing in x, and in z
     * where x > e, decreasing where x < e. So the least of the eight is at the
     * least x, with the least z if that x is right of the eye and the greatest
     * if left of it; the greatest likewise. Rounding is monotonic too: the
     * union of the corners' boxes from two projections per axis, where
     * fr_cull_point on each of the eight corners takes four each. */
    for (k = 0; k < 2; k++) {
        int64_t xa = lo[k] < hi[k] ? lo[k] : hi[k], xb = lo[k] < hi[k] ? hi[k] : lo[k];
        int16_t *b0 = k ? &out->y0 : &out->x0, *b1 = k ? &out->y1 : &out->x1;
        project_range(eye[k], xa, eye[2], xa >= eye[k] ? za : zb, b0, &unused);
        project_range(eye[k], xb, eye[2], xb >= eye[k] ? zb : za, &unused, b1);
    }
    return true;
}
