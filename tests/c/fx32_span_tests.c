/* fx32's plane shadows by row runs (fr_num_fx32.h, FK_PLANE_RUNS), checked on
 * this machine with 64-bit arithmetic the kernel does not use:
 *  - fk_run_pw's two-word parts are the exact R^2 |L - X|^2 and
 *    |(X - C) x (L - C)|^2 of the reduced integers (no factor overflows);
 *  - where fk_run_setup accepts a row, the pixels with g >= 0 are one run
 *    (the concavity the walk relies on), and fk_run_find finds exactly it
 *    from any hint: none, the previous row's, a wrong one, an empty one.
 * Built with -DFR_PROFILE=FR_NUM_FX32 (Makefile, test-c). */
#include <stdio.h>
#include <stdlib.h>

#include "../../firmware/core/fr_num.h"
#define XORSHIFT_SEED 0x2545F4914F6CDD1Du

#include "span_check.h"

static uint64_t w2(fr_w2 v) { return ((uint64_t)v.hi << 32) | v.lo; }

int main(void)
{
    int t, accepted = 0, nonempty = 0;
    for (t = 0; t < 20000; t++) {
        int32_t L[3], x0, x1, x, j;
        fr_sphere sp;
        fk_run g;
        int run_lo = -1, run_hi = -2, pieces = 0;
        bool prev = false;
        if (!span_row(t, L, &sp, &x0, &x1, &j)) continue;
        if (!fk_run_setup(L, &sp, x0, x1, j, &g)) continue;
        accepted++;
        for (x = x0; x <= x1; x++) {
            /* the two-word parts against 64-bit products of the same integers */
            int64_t mx = (int64_t)x * g.k1 - g.c1x, dx = (int64_t)g.l2x - (int64_t)x * g.k2;
            int64_t wx = (int64_t)g.my * g.ez - (int64_t)g.mz * g.ey;
            int64_t wy = (int64_t)g.mz * g.ex - mx * g.ez, wz = mx * g.ey - (int64_t)g.my * g.ex;
            uint64_t p = (uint64_t)g.r2 * ((uint64_t)(dx * dx) + g.dyz2);
            uint64_t w = (uint64_t)(wx * wx) + (uint64_t)(wy * wy) + (uint64_t)(wz * wz);
            fr_w2 P, W;
            bool in;
            CHECK(mx > -32768 && mx < 32768 && dx > -32768 && dx < 32768 && wx > -(1 << 30) &&
                  wx < (1 << 30), "a factor beyond its bound at x = %d", (int)x);
            fk_run_pw(&g, x, &P, &W);
            CHECK(w2(P) == p && w2(W) == w, "parts at x = %d differ from 64-bit", (int)x);
            in = p >= w;
            if (in && !prev) pieces++;
            if (in) { if (run_hi < run_lo) run_lo = x; run_hi = x; }
            prev = in;
        }
        CHECK(pieces <= 1, "%d runs on an accepted row (g not concave)", pieces);
        if (pieces) nonempty++;
        check_walk(&g, x0, x1, run_lo, run_hi, pieces);
    }
    CHECK(accepted > 5000 && nonempty > 1000, "only %d rows accepted, %d with a run", accepted,
          nonempty);
    printf("fx32 runs: %d rows accepted, %d with a run\n", accepted, nonempty);
    printf("%lu passed, %lu failed\n", checks - failures, failures);
    return failures != 0;
}
