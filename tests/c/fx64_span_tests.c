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

#if FK_NEAR_CULL
/* The far-sphere cull (fk_prep's near, docs/numerics.md) never rejects a
 * sphere the exact test finds: a hit's segment from an origin on the line from
 * the light toward the sphere's centre (offset sideways by up to R), at about
 * the distance of the sphere's nearest point (D - R - 2 units to D - R + 0.25),
 * where the cull's margin decides; scales from a few units to the range's limit. */
static void check_near_cull(void)
{
    static fr_scene s;
    int t, culled = 0, found = 0;
    for (t = 0; t < 200000; t++) {
        int32_t big = t % 3 == 0 ? 40 : (t % 3 == 1 ? 2000 : 29000), k;
        fr_sphere *sp = &s.spheres[0];
        fk_prep pp;
        fk_hit h;
        fk_seg g, exact;
        double u[3], dl, along, side[3];
        uint64_t dd = 0;
        bool cull, hit;
        memset(&s, 0, sizeof s);
        s.nlights = 1;
        s.nspheres = 1;
        for (k = 0; k < 3; k++) {
            s.lights[0][k] = coord(-big, big);
            sp->center[k] = coord(-big, big);
        }
        sp->radius = (int32_t)(1 + rnd() % ((uint64_t)(big > 300 ? 300 : big) * 4096));
        for (k = 0; k < 3; k++) {
            int64_t uk = (int64_t)sp->center[k] - s.lights[0][k];
            u[k] = (double)uk;
            dd += (uint64_t)(uk * uk);
            side[k] = ((double)(rnd() % 2001) - 1000.0) / 1000.0 * sp->radius;
        }
        dl = (double)fr_isqrt64(dd);
        if (dl < sp->radius + 3 * 4096.0) continue;
        along = dl - sp->radius - 2 * 4096.0 + (double)(rnd() % 9217);
        for (k = 0; k < 3; k++) {
            double pk = s.lights[0][k] + (u[k] + side[k] * (double)(t % 2)) / dl * along;
            h.p[k] = (int64_t)(pk * 16.0);
            h.lv[k] = fr_shl(s.lights[0][k], FK_TO_Q16) - h.p[k];
        }
        if (!fr_dir3(h.lv, &h.ld)) continue;
        fk_prep_sphere(&s, NULL, sp, &pp);
        fk_seg_from_hit(&g, &s, NULL, &h, 0);
        exact = g;
        exact.far_t = ~(uint64_t)0;               /* the exact test alone */
        cull = fr_umul32(pp.near, g.y) > g.far_t;
        hit = fk_seg_hits(&exact, sp, &pp);
        culled += cull;
        found += hit;
        CHECK(!(cull && hit), "t = %d: the cull rejects a sphere the segment meets", t);
        CHECK(fk_seg_hits(&g, sp, &pp) == (hit && !cull), "t = %d: fk_seg_hits is not cull + exact", t);
    }
    CHECK(culled > 20000 && found > 20000, "only %d culled, %d found", culled, found);
    printf("fx64 far-sphere cull: %d of 200000 segments culled, %d blocked\n", culled, found);
}
#endif

int main(void)
{
    static fr_scene s;
    int t, accepted = 0, nonempty = 0, blocked_px = 0;
    for (t = 0; t < 6000; t++) {
        int32_t x0, x1, x, j;
        fr_sphere *sp = &s.spheres[0];
        fk_run g;
        fk_prep pp;
        int run_lo = -1, run_hi = -2, pieces = 0;
        bool prev = false;
        memset(&s, 0, sizeof s);
        s.nlights = 1;
        s.nspheres = 1;
        if (!span_row(t, s.lights[0], sp, &x0, &x1, &j)) continue;
        if (!fk_run_setup(s.lights[0], sp, x0, x1, j, &g)) continue;
        fk_prep_sphere(&s, NULL, sp, &pp);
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
            hit = fk_seg_hits(&seg, sp, &pp);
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
#if FK_NEAR_CULL
    check_near_cull();
#endif
    printf("%lu passed, %lu failed\n", checks - failures, failures);
    return failures != 0;
}
