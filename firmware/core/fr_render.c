/* fr_render.c - the four ray-casting steps in exact-where-it-matters integer
 * arithmetic (docs/numerics.md).
 *
 * Visibility is decided exactly: with Q.12 inputs the discriminant of every
 * primary ray is an integer, kept per sphere along the row by exact forward
 * differences (it is a quadratic in the column), and whether a root lies in
 * (0, 1] is decided from signs of exact integers, never from a rounded root.
 * Only the position of the hit (for shading) and the shadow-window test use
 * rounded square roots. */
#include "fr_render.h"

/* Test builds (tests/c/probe.c) record each pixel's decisions through these
 * hooks, so classification and per-quantity errors can be checked against
 * the reference; in every other build they vanish. */
#ifdef FR_PROBE
#include "../../tests/c/fr_probe.h"
#else
#define FR_PROBE_HIT(i, k, inner, t30, n) ((void)(i))
#define FR_PROBE_LIGHT(i, l, fctr, lit, hf) ((void)0)
#define FR_PROBE_BG(i, lit) ((void)0)
#endif

#define ONE_Q16 ((int64_t)1 << 16)
/* one world unit squared, in the units of products of two coordinates */
#define ONE_SQ ((int64_t)FR_COORD_ONE * FR_COORD_ONE)
/* coordinate -> Q.16 (hit points) */
#define TO_Q16_SHIFT (16 - FR_COORD_FRAC)

FR_INLINE int64_t dot3(const int64_t a[3], const int64_t b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

FR_INLINE int64_t dot_q30(const int32_t a[3], const int32_t b[3])
{
    int64_t s = (int64_t)a[0] * b[0] + (int64_t)a[1] * b[1] + (int64_t)a[2] * b[2];
    return fr_rsr(s, FR_UNIT_FRAC);
}

static uint8_t round_div(uint64_t num, uint64_t den)
{
    uint64_t q = (2 * num + den) / (2 * den);
    return (uint8_t)(q > 255 ? 255 : q);
}

int fr_render_begin(fr_renderer *r, const fr_scene *s)
{
    int err = fr_scene_check(s, NULL, NULL);
    int i, k, lit;
    if (err != FR_OK) return err;
    r->scene = s;
    r->fx = s->effects;

    /* background colour for each count of lit lights: B*(f + (1-f)*lit/n),
     * rounded exactly from the Q.16 weight */
    for (lit = 0; lit <= s->nlights; lit++) {
        uint64_t w = (uint64_t)s->shadow_bg * s->nlights +
                     (uint64_t)(ONE_Q16 - s->shadow_bg) * (uint64_t)lit;
        uint64_t den = (uint64_t)s->nlights << 16;
        for (k = 0; k < 3; k++)
            r->bg[lit][k] = (r->fx & FR_FX_SHADOWS)
                ? round_div(s->background[k] * w, den) : s->background[k];
    }

    for (i = 0; i < s->nspheres; i++) {
        const fr_sphere *sp = &s->spheres[i];
        fr_sphere_prep *p = &r->prep[i];
        int64_t mm = 0, mx2;
        int q;
        for (k = 0; k < 3; k++) {
            p->m[k] = s->viewer[k] - sp->center[k];
            mm += (int64_t)p->m[k] * p->m[k];
        }
        p->c = mm - (int64_t)sp->radius * sp->radius;
        /* second difference of the discriminant along x: 2*one^2*(mx^2 - c) */
        mx2 = (int64_t)p->m[0] * p->m[0];
        p->d2 = fr_mul128(mx2 - p->c, 2 * ONE_SQ);
        r->view_box[i] = fr_cull_sphere(s->viewer, sp->center, sp->radius);
        /* insertion sort by the box's left edge: spheres enter a row in order */
        for (q = i; q > 0 && r->view_box[r->by_x0[q - 1]].x0 > r->view_box[i].x0; q--)
            r->by_x0[q] = r->by_x0[q - 1];
        r->by_x0[q] = (fr_sidx)i;
#if FR_FEATURE_SHADOWS
        for (k = 0; k < s->nlights; k++)
            r->light_box[k][i] = fr_cull_sphere(s->lights[k], sp->center, sp->radius);
#endif
    }
    return FR_OK;
}

#if FR_FEATURE_SHADOWS
/* Is the segment from a (Q.16) along d16 (Q.16, to the light) blocked by one of
 * the n candidate spheres cand[] other than skip? A root t must lie in
 * (eps/|d|, 1 - eps/|d|), eps = 1/256. With `at` (the segment's pixel as seen
 * from the light) only spheres whose footprint box contains it are tested.
 *
 * The origin's offset from each sphere is what decides self-shadow acne (a
 * point on a coincident or touching sphere), so it is kept in Q.16 and only
 * scaled down, by sh bits, for spheres so large or far that it would not fit
 * 25 bits; the resolution then stays below max(|m|, R) * 2^-24
 * (docs/numerics.md). With d in Q.D (D = 16 - sd) and m in Q.M (M = 16 - sh),
 * roots are u = -d.m +- sqrt(disc) in Q.(D+M), t = u / (|d|^2 2^(M-D)), and
 * the window (eps/|d|, 1 - eps/|d|) is (lo, hi) with lo = |d|_QD * 2^(M-8)
 * and hi = |d|^2 * 2^(M-D) - lo. */
FR_NOINLINE static bool segment_blocked(const fr_renderer *r, int l, const int64_t a[3],
                            const int64_t d16[3], int skip, const fr_sidx *cand,
                            int n, const fr_box *at)
{
    const fr_scene *s = r->scene;
    int64_t d[3], dd, len8, big = 0;
    unsigned sd = 0;
    int ci, k;
    /* the direction keeps Q.16 (its far end is the light: a light on a surface
     * needs it) unless the segment is longer than 4096 units */
    for (k = 0; k < 3; k++) {
        if (d16[k] > big) big = d16[k];
        if (-d16[k] > big) big = -d16[k];
    }
    while ((big >> sd) >= ((int64_t)1 << 28)) sd++;
    for (k = 0; k < 3; k++) d[k] = fr_asr(d16[k], sd);
    dd = dot3(d, d);
    len8 = (int64_t)fr_isqrt64((uint64_t)dd);
    for (ci = 0; ci < n; ci++) {
        int q = cand[ci];
        int64_t m[3], bh, c, sq, u0, u1, lo, hi, big;
        int64_t rad = fr_shl(s->spheres[q].radius, TO_Q16_SHIFT);
        unsigned sh = 0;
        fr_i128 disc;
        if (q == skip) continue;
        if (at && !fr_box_overlap(at, &r->light_box[l][q])) continue;
        big = rad;
        for (k = 0; k < 3; k++) {
            m[k] = a[k] - fr_shl(s->spheres[q].center[k], TO_Q16_SHIFT);
            if (m[k] > big) big = m[k];
            if (-m[k] > big) big = -m[k];
        }
        while ((big >> sh) >= ((int64_t)1 << 25)) sh++;
        if (sh) {
            for (k = 0; k < 3; k++) m[k] = fr_asr(m[k], sh);
            rad >>= sh;
        }
        bh = dot3(d, m);
        c = dot3(m, m) - rad * rad;
        /* both roots behind the origin: g(0) > 0 and the vertex behind it */
        if (c > 0 && bh >= 0) continue;
        disc = fr_i128_sub(fr_mul128(bh, bh), fr_mul128(dd, c));
        if (fr_i128_neg_p(disc)) continue;
        sq = (int64_t)fr_isqrt128(disc);
        lo = fr_shl(len8, 8 - sh);
        hi = (sd >= sh ? fr_shl(dd, sd - sh) : fr_asr(dd, sh - sd)) - lo;
        u0 = -bh - sq;
        u1 = -bh + sq;
        if ((u0 > lo && u0 < hi) || (u1 > lo && u1 < hi)) return true;
    }
    return false;
}

/* Per row and light: the spheres whose footprint covers the row (for plane
 * points), sorted by their left edge so the pixel sweep keeps only those that
 * cover the pixel; and those whose footprint meets the footprint of a sphere
 * this row can show (for sphere points: a hit on sphere k projects, from the
 * light, into k's own footprint). */
FR_NOINLINE static void shadow_row_setup(fr_renderer *r, uint16_t j)
{
    const fr_scene *s = r->scene;
    int l, q;
    for (l = 0; l < s->nlights; l++) {
        fr_box region;
        bool any = false;
        int nb = 0, ns = 0;
        region.x0 = region.y0 = FR_BOX_MAX;
        region.x1 = region.y1 = FR_BOX_MIN;
        for (q = 0; q < s->nspheres; q++) {
            const fr_box *v = &r->view_box[q], *b = &r->light_box[l][q];
            if (!fr_box_has_row(v, j) || v->x1 < 0 || v->x0 >= (int)s->width) continue;
            if (b->x0 > b->x1) continue;
            any = true;
            if (b->x0 < region.x0) region.x0 = b->x0;
            if (b->x1 > region.x1) region.x1 = b->x1;
            if (b->y0 < region.y0) region.y0 = b->y0;
            if (b->y1 > region.y1) region.y1 = b->y1;
        }
        for (q = 0; q < s->nspheres; q++) {
            const fr_box *b = &r->light_box[l][q];
            if (fr_box_has_row(b, j) && b->x1 >= 0 && b->x0 < (int)s->width) {
                int at = nb++;
                for (; at > 0 && r->light_box[l][r->bg_cand[l][at - 1]].x0 > b->x0; at--)
                    r->bg_cand[l][at] = r->bg_cand[l][at - 1];
                r->bg_cand[l][at] = (fr_sidx)q;
            }
            if (any && fr_box_overlap(b, &region)) r->sp_cand[l][ns++] = (fr_sidx)q;
        }
        r->n_bg[l] = (uint16_t)nb;
        r->n_sp[l] = (uint16_t)ns;
    }
}

/* Pixel bounds of the sphere point p (Q.16) seen from light l, allowing for
 * p's rounding; false when p is not below the light (then test everything). */
FR_NOINLINE static bool light_pixel(const fr_renderer *r, int l, const int64_t p[3], fr_box *out)
{
    const int32_t *e = r->scene->lights[l];
    int64_t q[3], lo[3], hi[3];
    fr_box b;
    int k;
    for (k = 0; k < 3; k++) {
        q[k] = fr_asr(p[k], TO_Q16_SHIFT);        /* coordinate format, floor */
        lo[k] = q[k] - 1;
        hi[k] = q[k] + 2;
    }
    if (hi[2] >= e[2] || lo[2] < 0) return false;
    /* the box [lo, hi]^3 around p projects inside the union of its corners' */
    if (!fr_cull_point(e, lo, out)) return false;
    for (k = 0; k < 4; k++) {
        int64_t c[3];
        c[0] = (k & 1) ? hi[0] : lo[0];
        c[1] = (k & 2) ? hi[1] : lo[1];
        c[2] = hi[2];
        if (!fr_cull_point(e, c, &b)) return false;
        if (b.x0 < out->x0) out->x0 = b.x0;
        if (b.x1 > out->x1) out->x1 = b.x1;
        if (b.y0 < out->y0) out->y0 = b.y0;
        if (b.y1 > out->y1) out->y1 = b.y1;
        c[2] = lo[2];
        if (!fr_cull_point(e, c, &b)) return false;
        if (b.x0 < out->x0) out->x0 = b.x0;
        if (b.x1 > out->x1) out->x1 = b.x1;
        if (b.y0 < out->y0) out->y0 = b.y0;
        if (b.y1 > out->y1) out->y1 = b.y1;
    }
    return true;
}
#endif

/* Shades the hit of sphere k at numerator num (t = num / a) on the ray d. */
FR_NOINLINE static void shade_hit(fr_renderer *r, int i, int k, bool inner, int64_t num,
                      int64_t a, const int64_t d[3], uint8_t out[3])
{
    const fr_scene *s = r->scene;
    const fr_sphere *sp = &s->spheres[k];
    int c;
#if FR_FEATURE_DIFFUSE
    const fr_sphere_prep *pp = &r->prep[k];
    uint64_t an = (uint64_t)a, nn = (uint64_t)num;
    int64_t t30, rel[3], p[3];
    int64_t acc[3];
    int32_t n[3] = {0, 0, 0}, vu[3] = {0, 0, 0};
    bool have_v = false;
    bool shiny = (r->fx & FR_FX_HIGHLIGHTS) && sp->ks != 0;
    int32_t kd_sd = (int32_t)(((int64_t)sp->kd * s->shadow_sd + (ONE_Q16 >> 1)) >> 16);
    int l;

    if (!(r->fx & FR_FX_DIFFUSE)) {
        FR_PROBE_HIT(i, k, inner, 0, n);   /* flat: which sphere is all there is */
        for (c = 0; c < 3; c++) out[c] = sp->color[c];
        return;
    }
    /* t = num / a in Q.30: scale both below 2^32 so num << 30 fits */
    while (an >= ((uint64_t)1 << 32)) { an >>= 1; nn >>= 1; }
    t30 = (int64_t)((nn << 30) / an);
    /* the hit point in Q.16: its offset from other spheres decides shadow
     * acne, so it keeps more bits than the scene's coordinates */
    for (c = 0; c < 3; c++) {
        rel[c] = fr_shl(pp->m[c], TO_Q16_SHIFT) + fr_rsr(t30 * d[c], 14 + FR_COORD_FRAC); /* p - C */
        p[c] = fr_shl(sp->center[c], TO_Q16_SHIFT) + rel[c];
        acc[c] = fr_shl((int64_t)sp->ka * sp->color[c], 30);
    }
    fr_unit3(rel, n);
    if (inner) for (c = 0; c < 3; c++) n[c] = -n[c];
    FR_PROBE_HIT(i, k, inner, t30, n);

    for (l = 0; l < s->nlights; l++) {
        int64_t lv[3], fctr;
        int32_t lu[3];
        bool lit = true;
        for (c = 0; c < 3; c++) lv[c] = fr_shl(s->lights[l][c], TO_Q16_SHIFT) - p[c];  /* Q.16 */
        fr_unit3(lv, lu);
        fctr = dot_q30(n, lu);
        if (fctr <= 0) {                  /* max(0, N.L) = 0: no term */
            FR_PROBE_LIGHT(i, l, fctr, true, 0);
            continue;
        }
        if (fctr > FR_UNIT_ONE) fctr = FR_UNIT_ONE;
#if FR_FEATURE_SHADOWS
        if (r->fx & FR_FX_SHADOWS) {
            fr_box at;
            if (light_pixel(r, l, p, &at))
                lit = !segment_blocked(r, l, p, lv, k, r->sp_cand[l], r->n_sp[l], &at);
            else
                lit = !segment_blocked(r, l, p, lv, k, r->by_x0, s->nspheres, NULL);
        }
#endif
        for (c = 0; c < 3; c++)
            acc[c] += (int64_t)(lit ? sp->kd : kd_sd) * sp->color[c] * fctr;
        FR_PROBE_LIGHT(i, l, fctr, lit, 0);
#if FR_FEATURE_HIGHLIGHTS
        if (lit && shiny) {
            int64_t h[3], hn;
            int32_t hu[3];
            if (!have_v) {
                int64_t v[3];
                for (c = 0; c < 3; c++) v[c] = fr_shl(pp->m[c], TO_Q16_SHIFT) - rel[c];  /* VP - p */
                fr_unit3(v, vu);
                have_v = true;
            }
            for (c = 0; c < 3; c++) h[c] = (int64_t)lu[c] + vu[c];
            fr_unit3(h, hu);
            hn = dot_q30(hu, n);
            if (hn > 0) {
                int64_t hf = fr_pow_q30((int32_t)(hn > FR_UNIT_ONE ? FR_UNIT_ONE : hn), sp->n);
                int64_t add = (int64_t)sp->ks * 255 * hf;
                for (c = 0; c < 3; c++) acc[c] += add;
                FR_PROBE_LIGHT(i, l, fctr, lit, hf);
                continue;
            }
        }
#else
        (void)shiny; (void)have_v; (void)vu;
#endif
    }
    for (c = 0; c < 3; c++) {
        int64_t v = (acc[c] + ((int64_t)1 << 45)) >> 46;   /* acc >= 0 */
        out[c] = (uint8_t)(v > 255 ? 255 : v);
    }
#else
    (void)r; (void)i; (void)inner; (void)num; (void)a; (void)d;
    for (c = 0; c < 3; c++) out[c] = sp->color[c];
#endif
}

/* The sweep over a row's plane-point candidates for one light: [start, next)
 * holds those whose footprint starts by the current pixel; ones that ended are
 * moved before start as they are met. */
typedef struct {
    uint16_t start[FR_MAX_LIGHTS], next[FR_MAX_LIGHTS];
} fr_bg_sweep;

FR_NOINLINE static void shade_background(fr_renderer *r, uint16_t i, uint16_t j,
                                         fr_bg_sweep *sw, uint8_t out[3])
{
    int lit = r->scene->nlights, c;
#if FR_FEATURE_SHADOWS
    if (r->fx & FR_FX_SHADOWS) {
        const fr_scene *s = r->scene;
        int64_t a[3], d[3];
        int l;
        a[0] = (int64_t)i << 16;   /* Q.16 */
        a[1] = (int64_t)j << 16;
        a[2] = 0;
        lit = 0;
        for (l = 0; l < s->nlights; l++) {
            fr_sidx *cand = r->bg_cand[l];
            int k;
            while (sw->next[l] < r->n_bg[l] && r->light_box[l][cand[sw->next[l]]].x0 <= (int)i)
                sw->next[l]++;
            for (k = sw->start[l]; k < sw->next[l]; k++) {
                if (r->light_box[l][cand[k]].x1 < (int)i) {   /* its footprint ended */
                    fr_sidx t = cand[k];
                    cand[k] = cand[sw->start[l]];
                    cand[sw->start[l]++] = t;
                }
            }
            d[0] = fr_shl(s->lights[l][0] - (int64_t)i * FR_COORD_ONE, TO_Q16_SHIFT);
            d[1] = fr_shl(s->lights[l][1] - (int64_t)j * FR_COORD_ONE, TO_Q16_SHIFT);
            d[2] = fr_shl(s->lights[l][2], TO_Q16_SHIFT);   /* Q.16 */
            if (!segment_blocked(r, l, a, d, -1, cand + sw->start[l],
                                 sw->next[l] - sw->start[l], NULL))
                lit++;
        }
        FR_PROBE_BG(i, lit);
    }
#else
    (void)i; (void)j; (void)sw;
#endif
    for (c = 0; c < 3; c++) out[c] = r->bg[lit][c];
}

/* Starts sphere k's exact row state at the pixel whose ray is d (x = d[0]). */
FR_NOINLINE static void row_state_at(fr_renderer *r, int k, const int64_t d[3], int64_t a)
{
    const fr_sphere_prep *p = &r->prep[k];
    fr_sphere_row *st = &r->row[k];
    int64_t step = (int64_t)p->m[0] * FR_COORD_ONE;    /* B = one * mx */
    int64_t bh = d[0] * p->m[0] + d[1] * p->m[1] + d[2] * p->m[2];
    /* D(i+1) - D(i) = 2B*bh + B^2 - c*(2*one*x + one^2) */
    fr_i128 dd = fr_i128_add(fr_mul128(2 * step, bh), fr_mul128(step, step));
    dd = fr_i128_sub(dd, fr_mul128(p->c, 2 * FR_COORD_ONE * d[0] + ONE_SQ));
    st->bh = bh;
    st->disc = fr_i128_sub(fr_mul128(bh, bh), fr_mul128(a, p->c));
    st->ddisc = dd;
}

int fr_render_row(fr_renderer *r, uint16_t j, uint8_t *rgb)
{
    const fr_scene *s = r->scene;
    int64_t d[3], a, ej;
    int i;
    int next = 0, nact = 0;
    fr_bg_sweep sweep;
    /* the pipeline of this frame, decided once: not per pixel inside the loop */
    const bool lighting = (r->fx & FR_FX_DIFFUSE) != 0;
    const bool shadows = (r->fx & FR_FX_SHADOWS) != 0;
#ifdef FR_PROBE
    const int32_t zero_n[3] = {0, 0, 0};
#endif
    if (s == NULL) return FR_ERR_NOSCENE;
    if (j >= s->height) return FR_ERR_RANGE;

    /* ray d = P1 - VP at column 0, coordinate format; a = |d|^2 */
    d[0] = -(int64_t)s->viewer[0];
    d[1] = (int64_t)j * FR_COORD_ONE - s->viewer[1];
    d[2] = -(int64_t)s->viewer[2];
    ej = d[1] * d[1] + d[2] * d[2];
    a = d[0] * d[0] + ej;
#if FR_FEATURE_SHADOWS
    if (shadows) {
        memset(&sweep, 0, sizeof sweep);
        shadow_row_setup(r, j);
    }
#endif

    for (i = 0; i < s->width; i++) {
        int best = -1, q;
        bool best_inner = false;
        int64_t best_num = 0;
        /* spheres whose box starts by this pixel join the active set */
        while (next < s->nspheres && r->view_box[r->by_x0[next]].x0 <= i) {
            int k = r->by_x0[next++];
            const fr_box *b = &r->view_box[k];
            if (b->y0 <= (int)j && (int)j <= b->y1 && b->x1 >= i) {
                row_state_at(r, k, d, a);
                r->active[nact++] = (fr_sidx)k;
            }
        }
        for (q = 0; q < nact; q++) {
            int k = r->active[q];
            fr_sphere_row *st = &r->row[k];
            const fr_sphere_prep *p = &r->prep[k];
            if (r->view_box[k].x1 < i) {          /* its span has ended */
                r->active[q--] = r->active[--nact];
                continue;
            }
            if (!fr_i128_neg_p(st->disc)) {
                int64_t bh = st->bh, c = p->c;
                int64_t g1 = a + 2 * bh + c;     /* g(1): pixel's power */
                bool before_end = a + bh >= 0;   /* vertex t* <= 1 */
                int hit = 0;                      /* 1 outer, 2 inner */
                if (c > 0 && bh < 0 && (g1 <= 0 || before_end)) hit = 1;
                else if ((c < 0 || bh < 0) && g1 >= 0 && before_end) hit = 2;
                if (hit) {
                    int64_t sq = (int64_t)fr_isqrt128(st->disc);
                    int64_t num = hit == 1 ? -bh - sq : -bh + sq;
                    if (num < 0) num = 0;
                    if (num > a) num = a;
                    /* nearest wins; ties keep the lower index */
                    if (best < 0 || num < best_num || (num == best_num && k < best)) {
                        best = k;
                        best_num = num;
                        best_inner = hit == 2;
                    }
                }
            }
            st->disc = fr_i128_add(st->disc, st->ddisc);
            st->ddisc = fr_i128_add(st->ddisc, p->d2);
            st->bh += (int64_t)p->m[0] * FR_COORD_ONE;
        }
        /* flat spheres and an unshadowed plane need no call at all */
        if (best >= 0) {
            if (lighting) shade_hit(r, i, best, best_inner, best_num, a, d, rgb + 3 * i);
            else memcpy(rgb + 3 * i, s->spheres[best].color, 3), FR_PROBE_HIT(i, best, best_inner, 0, zero_n);
        } else if (shadows) {
            shade_background(r, (uint16_t)i, j, &sweep, rgb + 3 * i);
        } else {
            memcpy(rgb + 3 * i, r->bg[s->nlights], 3);
        }
        a += 2 * FR_COORD_ONE * d[0] + ONE_SQ;
        d[0] += FR_COORD_ONE;
    }
    return FR_OK;
}
