/* fx64's plane shadows by runs (fr_num_fx64.h, FK_PLANE_RUNS), checked against
 * the segment test they stand in for:
 *  - where fk_run_setup accepts a row, fk_run_at's alpha s^2 + beta s + gamma
 *    is, at every pixel of the footprint, the very integer the segment test
 *    forms (fk_bg_disc), and its sign is the segment test's decision
 *    (fk_seg_hits on the plane point's segment);
 *  - the pixels with disc >= 0 are one run (the concavity the walk relies
 *    on), and fk_run_find finds exactly it from any hint.
 * Built for the default profile (Makefile, test-c). */
#include <stdio.h>
#include <string.h>

#include "../../firmware/core/fr_num.h"

#define XORSHIFT_SEED 0x5DEECE66DA3B1F27u
#include "span_check.h"

/* fk_seg_hits's discriminant for the plane point of pixel (i, j) and light l,
 * formed as the segment test forms it (the tests check fk_run_at against it) */
static fr_i128 fk_bg_disc(const fr_scene *s, int l, const fr_sphere *sp, int32_t i, int32_t j)
{
    int64_t m[3], bh, c, rad = fr_shl(sp->radius, FK_TO_Q16);
    fk_seg g;
    int k;
    fk_seg_from_bg(&g, s, NULL, l, (uint16_t)i, (uint16_t)j);   /* fx64 needs no frame */
    fk_seg_ready(&g);
    for (k = 0; k < 3; k++) m[k] = fk_seg_a(&g, k) - fr_shl(sp->center[k], FK_TO_Q16);
    bh = fk_dot3s(g.d, m);
    c = fk_dot3s(m, m) - fr_smul32((int32_t)rad, (int32_t)rad);
    return fk_disc(bh, fk_seg_dd(&g), c);
}

static bool same(fr_i128 a, fr_i128 b) { return a.lo == b.lo && a.hi == b.hi; }

int main(void)
{
    static fr_scene s;
    int t, accepted = 0, nonempty = 0, blocked_px = 0;
    for (t = 0; t < 6000; t++) {
        int32_t x0, x1, x, j;
        fr_sphere *sp = &s.spheres[0];
        fk_run g;
        int run_lo = -1, run_hi = -2, pieces = 0;
        bool prev = false;
        memset(&s, 0, sizeof s);
        s.nlights = 1;
        s.nspheres = 1;
        if (!span_row(t, s.lights[0], sp, &x0, &x1, &j)) continue;
        if (!fk_run_setup(s.lights[0], sp, x0, x1, j, &g)) continue;
        accepted++;
        for (x = x0; x <= x1; x++) {
            fk_run_val v;
            fk_seg seg;
            bool in, hit;
            fk_run_at(&g, x, &v);
            CHECK(same(v, fk_bg_disc(&s, 0, sp, x, j)), "disc at x = %d differs from the segment test's",
                  (int)x);
            in = fk_run_nonneg(&v);
            fk_seg_from_bg(&seg, &s, NULL, 0, (uint16_t)x, (uint16_t)j);
            hit = fk_seg_hits(&seg, sp, NULL);
            CHECK(in == hit, "x = %d: the run says %d, the segment test %d", (int)x, in, hit);
            if (in && !prev) pieces++;
            if (in) { if (run_hi < run_lo) run_lo = x; run_hi = x; blocked_px++; }
            prev = in;
        }
        CHECK(pieces <= 1, "%d runs on an accepted row (disc not concave)", pieces);
        if (pieces) nonempty++;
        check_walk(&g, x0, x1, run_lo, run_hi, pieces);
    }
    CHECK(accepted > 1000 && nonempty > 500, "only %d rows accepted, %d with a run", accepted,
          nonempty);
    printf("fx64 runs: %d rows accepted, %d with a run, %d shadowed pixels\n", accepted, nonempty,
           blocked_px);
    printf("%lu passed, %lu failed\n", checks - failures, failures);
    return failures != 0;
}
