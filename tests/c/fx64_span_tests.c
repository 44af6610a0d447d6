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
        fk_prep pp, none;
        fk_ray ray;
        fk_hit h;
        fk_seg g;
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
        memset(&none, 0, sizeof none);   /* the origin on no sphere: near 0 */
        memset(&ray, 0, sizeof ray);     /* (its fk_mcache empty) */
        h.pp = &none;
        h.ray = &ray;
        fk_seg_from_hit(&g, &s, NULL, &h, 0);
        cull = fk_hit_far(&h, fk_hit_far_bound(&h, 0), &pp);
        hit = fk_seg_hits(&g, sp, &pp);           /* the exact test alone */
        culled += cull;
        found += hit;
        CHECK(!(cull && hit), "t = %d: the cull rejects a sphere the segment meets", t);
        CHECK(!fk_hit_far(&h, fk_hit_far_bound(&h, 1), &pp), "t = %d: light 1 culled by light 0's near", t);
    }
    CHECK(culled > 20000 && found > 20000, "only %d culled, %d found", culled, found);
    printf("fx64 far-sphere cull: %d of 200000 segments culled, %d blocked\n", culled, found);
}
#endif

#if FK_HIT_FAR
#include <math.h>

/* fk_frame_prep's bit (every lit outer point of sphere 0 clear of sphere 1)
 * never hides a shadow: points of sphere 0 drawn on its lit side within a few
 * Q.12 units of the tangent circle seen from the light (where |L - p| is
 * largest), in Q.16 as hits are, with fk_normal's N and fr_dir_dot's N.L;
 * sphere 1 either with its near (fk_prep) a few Q.12 units either side of
 * sqrt(D^2 - R^2), where the bit's bound decides, or somewhere on such a
 * point's segment, a real blocker. Where the bit is set every lit point has
 * |L - p| < near of sphere 1 (which the far-sphere cull needs) and its
 * exact test finds nothing. */
static void check_frame_clear(void)
{
    static fr_scene s;
    int t, set = 0, lit = 0, blocked = 0, far = 0;
    for (t = 0; t < 40000; t++) {
        int32_t big = t % 3 == 0 ? 40 : (t % 3 == 1 ? 2000 : 29000), k;
        fr_sphere *sk = &s.spheres[0], *sq = &s.spheres[1];
        fk_prep pp[2];
        fk_ray ray;
        fk_frame f;
        double u[3], w[3], v[3], D, R, T, nrm, cphi, sphi, dq, pd[3];
        int n;
        bool clear;
        memset(&s, 0, sizeof s);
        s.nlights = 1;
        s.nspheres = 2;
        for (k = 0; k < 3; k++) {
            s.lights[0][k] = coord(-big, big);
            sk->center[k] = coord(-big, big);
        }
        sk->radius = (int32_t)(1 + rnd() % ((uint64_t)(big > 300 ? 300 : big) * 4096));
        for (k = 0; k < 3; k++) u[k] = (double)s.lights[0][k] - sk->center[k];   /* C -> L, Q.12 */
        D = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        R = sk->radius;
        if (D < R + 8 * 4096.0) continue;
        T = sqrt(D * D - R * R);
        for (k = 0; k < 3; k++) u[k] /= D;
        /* w: a unit vector across u */
        w[0] = -u[1]; w[1] = u[0]; w[2] = 0;
        if (fabs(u[2]) > 0.9) { w[0] = 0; w[1] = -u[2]; w[2] = u[1]; }
        nrm = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        for (k = 0; k < 3; k++) w[k] /= nrm;
        v[0] = u[1] * w[2] - u[2] * w[1];
        v[1] = u[2] * w[0] - u[0] * w[2];
        v[2] = u[0] * w[1] - u[1] * w[0];
        /* sphere 1: near its bound (t even) or on a lit point's segment (odd, below) */
        sq->radius = (int32_t)(1 + rnd() % ((uint64_t)(big > 300 ? 300 : big) * 4096));
        if (t % 2 == 0) {
            double a = (double)(rnd() % 6283) / 1000.0, e[3];
            dq = T + sq->radius + 4096.0 + D / 262144.0 + ((double)(rnd() % 33) - 16.0);
            for (k = 0; k < 3; k++) e[k] = cos(a) * w[k] + sin(a) * v[k];
            for (k = 0; k < 3; k++)   /* a direction from L away from C_0, scaled to dq */
                sq->center[k] = (int32_t)llround(s.lights[0][k] + dq * (0.6 * e[k] - 0.8 * u[k]) /
                                                 sqrt(0.36 + 0.64));
        }
        for (n = 0; n < 8; n++) {
            /* a point at angle phi from u with cos phi = R / D + delta: lit for delta > 0,
             * |L - p| within a few Q.12 units of T */
            double a = (double)(rnd() % 6283) / 1000.0, delta = (double)(rnd() % 1000) * 2.0 / (R * 1000.0 + 1.0) / (D / R);
            int32_t rel[3];
            fk_hit h;
            fk_seg g;
            double dl;
            cphi = R / D + delta;
            if (cphi >= 1) continue;
            sphi = sqrt(1 - cphi * cphi);
            for (k = 0; k < 3; k++)
                pd[k] = sk->center[k] + R * (cphi * u[k] + sphi * (cos(a) * w[k] + sin(a) * v[k]));
            for (k = 0; k < 3; k++) {
                h.p[k] = (int64_t)llround(pd[k] * 16.0);
                rel[k] = (int32_t)(h.p[k] - (int64_t)sk->center[k] * 16);
                h.lv[k] = fr_shl(s.lights[0][k], FK_TO_Q16) - h.p[k];
            }
            if (t % 2 == 1 && n == 0) {   /* a blocker on this point's segment */
                double fr = 0.05 + (double)(rnd() % 900) / 1000.0;
                for (k = 0; k < 3; k++)
                    sq->center[k] = (int32_t)llround(pd[k] + fr * (s.lights[0][k] - pd[k]));
            }
            if (!fr_dir3(h.lv, &h.ld)) continue;
            fk_prep_sphere(&s, NULL, sk, &pp[0]);
            fk_prep_sphere(&s, NULL, sq, &pp[1]);
            fk_frame_init(&s, &f);
            fk_frame_prep(&s, &f, pp);
            fk_normal(&pp[0], sk, rel, h.n);
            h.pp = &pp[0];
            memset(&ray, 0, sizeof ray);
            h.ray = &ray;
            if (fr_dir_dot(&h.ld, h.n) <= 0) continue;   /* not lit: no segment test */
            lit++;
            clear = fk_hit_clear(&f, 0, 0, false);
            set += clear;
            dl = 0;
            for (k = 0; k < 3; k++) dl += (double)h.lv[k] * (double)h.lv[k];
            dl = sqrt(dl) / 16.0;   /* |L - p|, Q.12 */
            CHECK(!clear || dl < (double)pp[1].near, "t = %d: bit set, |L - p| %.3f >= near %u (Q.12)",
                  t, dl, (unsigned)pp[1].near);
            fk_seg_from_hit(&g, &s, NULL, &h, 0);
            if (fk_seg_hits(&g, sq, &pp[1])) {
                blocked++;
                CHECK(!clear, "t = %d: bit set on a shadowed lit point", t);
            }
            {   /* fk_hit_far's skip of the product (near within a unit of the hit
                 * sphere's) never changes its answer at a real hit */
                uint32_t b = fk_hit_far_bound(&h, 0);
                bool prod = fr_hi32(fr_umul32(pp[1].near, h.ld.y)) > b;
                far += prod;
                CHECK(fk_hit_far(&h, b, &pp[1]) == prod, "t = %d: fk_hit_far's skip changed it", t);
            }
            CHECK(!fk_hit_clear(&f, 1, 0, false) && !fk_hit_clear(&f, 0, 0, true),
                  "t = %d: the bit is light 0's, outer hits'", t);
        }
    }
    CHECK(set > 20000 && lit - set > 20000 && blocked > 5000 && far > 20000,
          "only %d of %d lit points clear, %d blocked, %d far", set, lit, blocked, far);
    printf("fx64 frame clear: %d of %d lit points clear, %d blocked, %d far\n", set, lit, blocked, far);
}
#endif

/* fk_seg_misses (the 14-bit reject) never rejects a sphere the exact test
 * finds: segments from beyond the sphere to the light whose line passes within
 * either side of the rim by up to D 2^-12 + 64 Q.12 units (where the
 * reject's margin, about D 2^-9, decides), at scales from tens of units to the range's limit;
 * hits' segments (a 30-bit cut of d) and plane pixels' alike. */
static void check_misses(void)
{
    static fr_scene s;
    int t, rejected = 0, found = 0;
    for (t = 0; t < 200000; t++) {
        int32_t big = t % 3 == 0 ? 60 : (t % 3 == 1 ? 2000 : 29000), k;
        fr_sphere *sp = &s.spheres[0];
        fk_prep pp;
        fk_ray ray;
        fk_hit h;
        fk_seg g, exact;
        double u[3], w[3], D, nrm, off, back, q[3];
        bool miss, hit;
        memset(&s, 0, sizeof s);
        s.nlights = 1;
        s.nspheres = 1;
        for (k = 0; k < 3; k++) {
            s.lights[0][k] = coord(-big, big);
            sp->center[k] = coord(-big, big);
        }
        sp->radius = (int32_t)(1 + rnd() % ((uint64_t)(big > 300 ? 300 : big) * 4096));
        for (k = 0; k < 3; k++) u[k] = (double)sp->center[k] - s.lights[0][k];
        D = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        if (D < sp->radius + 4 * 4096.0) continue;
        for (k = 0; k < 3; k++) w[k] = (double)((int64_t)(rnd() % 2001) - 1000);
        nrm = (w[0] * u[0] + w[1] * u[1] + w[2] * u[2]) / (D * D);
        for (k = 0; k < 3; k++) w[k] -= nrm * u[k];   /* across C - L */
        nrm = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        if (nrm == 0) continue;
        /* the line through L and q, q a point R + off from the centre, across */
        off = sp->radius + ((double)(rnd() % 8193) - 4096.0) / 4096.0 * (D / 4096.0 + 64.0);
        back = D + sp->radius + 4096.0 + (double)(rnd() % 40000);
        for (k = 0; k < 3; k++) q[k] = sp->center[k] + off * w[k] / nrm;
        for (k = 0; k < 3; k++) {
            double dir = q[k] - s.lights[0][k], len;
            len = sqrt((q[0] - s.lights[0][0]) * (q[0] - s.lights[0][0]) +
                       (q[1] - s.lights[0][1]) * (q[1] - s.lights[0][1]) +
                       (q[2] - s.lights[0][2]) * (q[2] - s.lights[0][2]));
            h.p[k] = (int64_t)llround((s.lights[0][k] + dir / len * back) * 16.0);
            h.lv[k] = fr_shl(s.lights[0][k], FK_TO_Q16) - h.p[k];
        }
        fk_prep_sphere(&s, NULL, sp, &pp);
        if (t % 2 == 0) {                 /* a hit's segment */
            if (!fr_dir3(h.lv, &h.ld)) continue;
            h.pp = &pp;
            memset(&ray, 0, sizeof ray);  /* (an empty fk_mcache: the scene changed) */
            h.ray = &ray;
            fk_seg_from_hit(&g, &s, NULL, &h, 0);
        } else {                          /* a plane pixel's, cut from its own d */
            if (h.p[0] < 0 || h.p[1] < 0 || h.p[0] >= (int64_t)65535 << 16 || h.p[1] >= (int64_t)65535 << 16)
                continue;
            s.lights[0][2] -= (int32_t)(h.p[2] >> 4);   /* (the origin on z = 0) */
            fk_seg_from_bg(&g, &s, NULL, 0, (uint16_t)(h.p[0] >> 16), (uint16_t)(h.p[1] >> 16));
        }
        fk_seg_ready(&g);
        exact = g;
        exact.vv = 0;                     /* (vv = 0: no 14-bit reject) */
        miss = fk_seg_misses(&g, sp);
#if FK_HIT_FAR
        /* a hit's second test of the pair takes C - L's part from the row's cache */
        CHECK(t % 2 == 1 || (ray.mc.sp == sp && fk_seg_misses(&g, sp) == miss),
              "t = %d: the cached pair decides otherwise", t);
        exact.mc = NULL;
#endif
        hit = fk_seg_hits(&exact, sp, &pp);
        rejected += miss;
        found += hit;
        CHECK(!(miss && hit), "t = %d: the 14-bit reject rejects a sphere the segment meets", t);
    }
    CHECK(rejected > 10000 && found > 20000, "only %d rejected, %d found", rejected, found);
    printf("fx64 14-bit reject: %d of 200000 segments rejected, %d blocked\n", rejected, found);
}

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
#if FK_HIT_FAR
    check_frame_clear();
#endif
    check_misses();
    printf("%lu passed, %lu failed\n", checks - failures, failures);
    return failures != 0;
}
