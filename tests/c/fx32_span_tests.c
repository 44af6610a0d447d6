/* fx32's plane shadows by row runs (fr_num_fx32.h, FK_BG_SPAN), checked on
 * this machine with 64-bit arithmetic the kernel does not use:
 *  - fk_span_pw's two-word parts are the exact R^2 |L - X|^2 and
 *    |(X - C) x (L - C)|^2 of the reduced integers (no factor overflows);
 *  - where fk_span_setup accepts a row, the pixels with g >= 0 are one run
 *    (the concavity the walk relies on), and fk_span_run finds exactly it
 *    from any hint: none, the previous row's, a wrong one, an empty one.
 * Built with -DFR_PROFILE=FR_NUM_FX32 (Makefile, test-c). */
#include <stdio.h>
#include <stdlib.h>

#include "../../firmware/core/fr_num.h"
#define XORSHIFT_SEED 0x2545F4914F6CDD1Du
#include "xorshift.h"

static unsigned long checks, failures;
#define CHECK(cond, ...)                                                      \
    do {                                                                      \
        checks++;                                                             \
        if (!(cond)) {                                                        \
            if (failures++ < 20) { printf("FAIL %s:%d: ", __FILE__, __LINE__); \
                                   printf(__VA_ARGS__); printf("\n"); }       \
        }                                                                     \
    } while (0)

/* a coordinate in Q.12 within [lo, hi) world units */
static int32_t coord(int32_t lo, int32_t hi)
{
    return (int32_t)(lo * 4096 + (int64_t)(rnd() % ((uint64_t)(hi - lo) * 4096)));
}

static uint64_t w2(fk_w2 v) { return ((uint64_t)v.hi << 32) | v.lo; }

int main(void)
{
    int t, accepted = 0, nonempty = 0;
    for (t = 0; t < 20000; t++) {
        /* scales from a few units to the range's limit */
        int32_t big = t % 4 == 0 ? 40 : (t % 4 == 1 ? 600 : (t % 4 == 2 ? 5000 : 29000));
        int32_t width = 1 + (int32_t)(rnd() % 400), j = (int32_t)(rnd() % 300);
        int32_t L[3], x0, x1, x;
        fr_sphere sp;
        fk_span g;
        int16_t lo, hi;
        int run_lo = -1, run_hi = -2, pieces = 0, h;
        bool prev = false;
        /* a sphere on the line from the light to a pixel near row j, so most
         * rows cross its shadow; every tenth anywhere */
        L[0] = coord(-big, big);
        L[1] = coord(-big, big);
        L[2] = coord(3, big + 4);
        sp.radius = (int32_t)(1 + rnd() % ((uint64_t)(big > 200 ? 200 : big) * 4096));
        if (t % 10 == 0) {
            sp.center[0] = coord(-big / 2, big / 2 + 1);
            sp.center[1] = coord(-big / 2, big / 2 + 1);
            sp.center[2] = (int32_t)(sp.radius + 4096 + rnd() % (uint64_t)(L[2] + 1));
            x0 = (int32_t)(rnd() % (uint64_t)width);
            x1 = x0 + (int32_t)(rnd() % (uint64_t)(width - x0));
        } else {
            double px = (double)(rnd() % 400), py = (double)j, f;
            int32_t room = L[2] - 2 * sp.radius - 2 * 4096;
            if (room <= 0) continue;
            sp.center[2] = sp.radius + 4096 + (int32_t)(rnd() % (uint64_t)room);
            f = (double)(L[2] - sp.center[2]) / L[2];   /* from L toward the pixel */
            sp.center[0] = (int32_t)(L[0] + (px * 4096 - L[0]) * f);
            sp.center[1] = (int32_t)(L[1] + (py * 4096 + (double)(rnd() % 8192) - 4096 - L[1]) * f);
            x0 = (int32_t)(px > 60 ? px - 60 : 0);
            x1 = (int32_t)px + 60;
        }
        if (!fk_span_setup(L, &sp, x0, x1, j, &g)) continue;
        accepted++;
        for (x = x0; x <= x1; x++) {
            /* the two-word parts against 64-bit products of the same integers */
            int64_t mx = (int64_t)x * g.k1 - g.c1x, dx = (int64_t)g.l2x - (int64_t)x * g.k2;
            int64_t wx = (int64_t)g.my * g.ez - (int64_t)g.mz * g.ey;
            int64_t wy = (int64_t)g.mz * g.ex - mx * g.ez, wz = mx * g.ey - (int64_t)g.my * g.ex;
            uint64_t p = (uint64_t)g.r2 * ((uint64_t)(dx * dx) + g.dyz2);
            uint64_t w = (uint64_t)(wx * wx) + (uint64_t)(wy * wy) + (uint64_t)(wz * wz);
            fk_w2 P, W;
            bool in;
            CHECK(mx > -32768 && mx < 32768 && dx > -32768 && dx < 32768 && wx > -(1 << 30) &&
                  wx < (1 << 30), "a factor beyond its bound at x = %d", (int)x);
            fk_span_pw(&g, x, &P, &W);
            CHECK(w2(P) == p && w2(W) == w, "parts at x = %d differ from 64-bit", (int)x);
            in = p >= w;
            if (in && !prev) pieces++;
            if (in) { if (run_hi < run_lo) run_lo = x; run_hi = x; }
            prev = in;
        }
        CHECK(pieces <= 1, "%d runs on an accepted row (g not concave)", pieces);
        if (pieces) nonempty++;
        for (h = 0; h < 5; h++) {
            /* hints: none, the run itself, a random pair, an empty one, far off */
            if (h == 0) lo = FK_SPAN_NONE, hi = 0;
            else if (h == 1) lo = (int16_t)run_lo, hi = (int16_t)run_hi;
            else if (h == 2) lo = (int16_t)(x0 + (int)(rnd() % (uint64_t)(x1 - x0 + 1))),
                             hi = (int16_t)(lo + (int)(rnd() % 40));
            else if (h == 3) hi = (int16_t)(x0 + (int)(rnd() % (uint64_t)(x1 - x0 + 1))),
                             lo = (int16_t)(hi + 1);
            else lo = (int16_t)(x1 + 50), hi = (int16_t)(x1 + 90);
            fk_span_run(&g, x0, x1, &lo, &hi);
            if (pieces)
                CHECK(lo == run_lo && hi == run_hi, "hint %d: run [%d, %d], want [%d, %d]", h,
                      lo, hi, run_lo, run_hi);
            else
                CHECK(lo == hi + 1 && hi >= x0 && hi <= x1, "hint %d: [%d, %d] for no run", h,
                      lo, hi);
        }
    }
    CHECK(accepted > 5000 && nonempty > 1000, "only %d rows accepted, %d with a run", accepted,
          nonempty);
    printf("fx32 runs: %d rows accepted, %d with a run\n", accepted, nonempty);
    printf("%lu passed, %lu failed\n", checks - failures, failures);
    return failures != 0;
}
