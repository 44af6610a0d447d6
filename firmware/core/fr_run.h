/* fr_run.h - plane shadows by runs (FK_PLANE_RUNS), the part every kernel
 * shares: the run of a row's pixels where a concave function g of the pixel
 * is >= 0, found by walking from a hint with exact evaluations.
 *
 * A kernel includes this after defining, for one row and footprint:
 *   fk_run                      what g needs (set up by the kernel)
 *   fk_run_val                  g at a pixel, in whatever exact form
 *   fk_run_at(g, x, &v)         v = g(x)
 *   fk_run_nonneg(&v)           g(x) >= 0: the pixel is in the shadow
 *   fk_run_gt(&a, &b)           g(x) > g(y), for a = g(x), b = g(y)
 * Concavity is the kernel's to guarantee (its set-up refuses a row where it
 * does not hold): then the pixels with g >= 0 are one run, and the walk
 * finds exactly it from any hint. The hint (the previous row's run) only
 * saves evaluations, so rows may be rendered in any order. */
#ifndef FR_RUN_H
#define FR_RUN_H

FR_INLINE bool fk_run_in(const fk_run *g, int32_t x)
{
    fk_run_val v;
    fk_run_at(g, x, &v);
    return fk_run_nonneg(&v);
}

/* The run [lo, hi] of pixels in [x0, x1] with g >= 0, or lo = hi + 1 (hi: the
 * pixel where g is largest) when there is none. *lo, *hi hold the previous
 * row's answer on entry (a hint only: any values give the same result). */
FR_INLINE void fk_run_find(const fk_run *g, int32_t x0, int32_t x1, int16_t *lo, int16_t *hi)
{
    int32_t p, a, b, hlo = *lo, hhi = *hi;
    bool had = hlo != FK_RUN_NONE && hlo <= hhi;
    fk_run_val v, v2;
    p = hlo == FK_RUN_NONE ? (x0 + x1) / 2 : (had ? (hlo + hhi) / 2 : hhi);
    if (p < x0) p = x0;
    if (p > x1) p = x1;
    fk_run_at(g, p, &v);
    v2 = v;   /* (set before use below; this keeps compilers from doubting it) */
    if (!fk_run_nonneg(&v)) {
        /* uphill (g is concave) until g >= 0 or the maximum */
        int dir = 0;
        if (p < x1) {
            fk_run_at(g, p + 1, &v2);
            if (fk_run_gt(&v2, &v)) dir = 1;
        }
        if (!dir && p > x0) {
            fk_run_at(g, p - 1, &v2);
            if (fk_run_gt(&v2, &v)) dir = -1;
        }
        while (dir) {
            p += dir;
            v = v2;
            if (fk_run_nonneg(&v) || p + dir < x0 || p + dir > x1) break;
            fk_run_at(g, p + dir, &v2);
            if (!fk_run_gt(&v2, &v)) break;
        }
        if (!fk_run_nonneg(&v)) {
            *lo = (int16_t)(p + 1);
            *hi = (int16_t)p;
            return;
        }
    }
    /* p is in the run: its ends, from the hint's ends where they bracket p */
    a = had && hlo >= x0 && hlo < p ? hlo : p;
    if (a < p && !fk_run_in(g, a)) {
        do a++; while (a < p && !fk_run_in(g, a));
    } else {
        while (a > x0 && fk_run_in(g, a - 1)) a--;
    }
    b = had && hhi <= x1 && hhi > p ? hhi : p;
    if (b > p && !fk_run_in(g, b)) {
        do b--; while (b > p && !fk_run_in(g, b));
    } else {
        while (b < x1 && fk_run_in(g, b + 1)) b++;
    }
    *lo = (int16_t)a;
    *hi = (int16_t)b;
}

#endif
