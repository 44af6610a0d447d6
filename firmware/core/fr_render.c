/* fr_render.c - the four ray-casting steps, the same for every number profile:
 * the row loop, the active list of spheres whose screen bounds cover the
 * pixel, the per-frame pipeline decisions, shadow culling and the shading
 * combine. The arithmetic (row setup, the per-pixel discriminant, hit point,
 * unit vectors, dot, pow, the shadow segment test) is the profile's kernel,
 * fr_num_*.h, selected by FR_PROFILE (docs/numerics.md). */
#include "fr_render.h"

/* Per-pixel hooks: a test build supplies them (the probe library force-includes
 * tests/c/fr_probe.h) to check each pixel's decisions against the reference;
 * in every other build they vanish. */
#ifndef FR_PROBE_HIT
#define FR_PROBE_HIT(i, k, inner, hit) ((void)(i))   /* a lit sphere's hit (fk_hit *) */
#endif
#ifndef FR_PROBE_FLAT
#define FR_PROBE_FLAT(i, k, inner) ((void)(i))       /* a sphere drawn in its flat colour */
#endif
#ifndef FR_PROBE_LIGHT
#define FR_PROBE_LIGHT(i, l, fctr, lit, hf) ((void)0)
#endif
#ifndef FR_PROBE_BG
#define FR_PROBE_BG(i, lit) ((void)0)
#endif

#define ONE_Q16 ((int64_t)1 << 16)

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
    fk_frame_init(s, &r->frame);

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
        int q;
        fk_prep_sphere(s, &r->frame, sp, &r->prep[i]);
        r->view_box[i] = fr_cull_sphere(s->viewer, sp->center, sp->radius);
        /* insertion sort by the box's left edge: spheres enter a row in order */
        for (q = i; q > 0 && r->view_box[r->by_x0[q - 1]].x0 > r->view_box[i].x0; q--)
            r->by_x0[q] = r->by_x0[q - 1];
        r->by_x0[q] = (fr_sidx)i;
#if FR_FEATURE_SHADOWS
        for (k = 0; k < s->nlights; k++) {
            r->light_box[k][i] = fr_cull_sphere(s->lights[k], sp->center, sp->radius);
#if FR_USE_RUNS
            r->run_lo[k][i] = FK_RUN_NONE;   /* no run yet: the first row starts mid-footprint */
#endif
            /* and by the footprint's left edge, so each row's candidate lists
             * come out sorted without a sort per row */
            for (q = i; q > 0 && r->light_box[k][r->by_lx0[k][q - 1]].x0 > r->light_box[k][i].x0; q--)
                r->by_lx0[k][q] = r->by_lx0[k][q - 1];
            r->by_lx0[k][q] = (fr_sidx)i;
        }
#endif
    }
#if FK_HIT_FAR
    fk_frame_prep(s, &r->frame, r->prep);
#endif
    return FR_OK;
}

#if FR_FEATURE_SHADOWS

/* The first of the n candidates cand[] (sorted by x0, as sp_cand is) whose
 * footprint can reach the pixel box at: no footprint is wider than sp_w, so
 * those start in [at.x0 - sp_w, at.x1]. With a handful of candidates the scan
 * from 0 is enough (those it could skip fail the overlap test anyway). */
FR_ALWAYS_INLINE int first_reach(const fr_renderer *r, int l, const fr_sidx *cand, int n,
                                 const fr_box *at)
{
#if FR_MAX_SPHERES > 8
    if (at && n > 8) {
        int lo = 0, hi = n, from = at->x0 - r->sp_w[l];
        while (lo < hi) {
            int mid = (lo + hi) / 2;
            if (r->light_box[l][cand[mid]].x0 < from) lo = mid + 1;
            else hi = mid;
        }
        return lo;
    }
#else
    (void)r; (void)l; (void)cand; (void)n; (void)at;
#endif
    return 0;
}

/* Is the segment g blocked by one of the n candidate spheres cand[] other than
 * skip? With `at` (the segment's pixel as seen from the light) only spheres
 * whose footprint box contains it are tested; the test itself, a root in
 * (eps/|d|, 1 - eps/|d|), is the kernel's. */
FR_NOINLINE static bool segment_blocked(const fr_renderer *r, int l, fk_seg *g, int skip,
                            const fr_sidx *cand, int n, const fr_box *at)
{
    int ci = first_reach(r, l, cand, n, at);
    for (; ci < n; ci++) {
        int q = cand[ci];
        if (q == skip) continue;
        if (at) {
            if (r->light_box[l][q].x0 > at->x1) break;
            if (!fr_box_overlap(at, &r->light_box[l][q])) continue;
        }
        if (fk_seg_hits(g, &r->scene->spheres[q], &r->prep[q])) return true;
    }
    return false;
}

#if FK_HIT_FAR
/* segment_blocked for hit h (on sphere skip) and light l, with shade_hit's
 * choice of candidates made here (four arguments, all in registers); the
 * segment is made only for a candidate that fk_hit_far leaves (the far-sphere
 * cull needs none of it) */
FR_NOINLINE static bool hit_blocked(const fr_renderer *r, int l, const fk_hit *h, int skip)
{
    const fr_scene *s = r->scene;
    const fr_sidx *cand = r->sp_cand[l];
    const fr_box *at = FK_NO_LIGHT_BOX ? NULL : &r->light_box[l][skip];
    int32_t qz = fk_hit_floor_z(h);
    int n = r->n_sp[l];
    fk_seg g;
    bool made = false;
    uint32_t far = fk_hit_far_bound(h, l);
    int ci;
    /* p and its blockers all shade the plane point behind p: k's footprint and
     * the row's candidates, unless p is not below the light: then every sphere */
    if (qz + 2 >= s->lights[l][2] || qz - 1 < 0) {
        cand = r->by_x0;
        n = s->nspheres;
        at = NULL;
    }
    ci = first_reach(r, l, cand, n, at);
    for (; ci < n; ci++) {
        int q = cand[ci];
        if (q == skip) continue;
        if (at) {
            if (r->light_box[l][q].x0 > at->x1) break;
            if (!fr_box_overlap(at, &r->light_box[l][q])) continue;
        }
        if (fk_hit_far(h, far, &r->prep[q])) continue;
        if (!made) {
            fk_seg_from_hit(&g, s, &r->frame, h, l);
            made = true;
        }
        if (fk_seg_hits(&g, &s->spheres[q], &r->prep[q])) return true;
    }
    return false;
}
#endif

/* Per row and light: the spheres whose footprint covers the row (for plane
 * points), sorted by their left edge so the pixel sweep keeps only those that
 * cover the pixel; and those whose footprint meets the footprint of a sphere
 * this row can show (for sphere points: a hit on sphere k projects, from the
 * light, into k's own footprint). */
FR_NOINLINE static void shadow_row_setup(fr_renderer *r, uint16_t j)
{
    const fr_scene *s = r->scene;
    int l, q, k;
    for (l = 0; l < s->nlights; l++) {
        fr_box region;
        bool any = false;
        int nb = 0, ns = 0, w = 0;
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
        for (k = 0; k < s->nspheres; k++) {
            fr_sidx q = r->by_lx0[l][k];
            const fr_box *b = &r->light_box[l][q];
            if (fr_box_has_row(b, j) && b->x1 >= 0 && b->x0 < (int)s->width) r->bg_cand[l][nb++] = q;
            if (any && fr_box_overlap(b, &region)) {
                r->sp_cand[l][ns++] = q;
                if (b->x1 - b->x0 > w) w = b->x1 - b->x0;
            }
        }
        r->sp_w[l] = (int16_t)w;
        r->n_bg[l] = (uint16_t)nb;
        r->n_sp[l] = (uint16_t)ns;
    }
}

#endif

#if FR_FEATURE_DIFFUSE && FR_FEATURE_HIGHLIGHTS
/* The highlight factor (H.N)^n, 0 where H.N <= 0. Out of line: its
 * temporaries stay off shade_hit's frame, which the shadow tests sit on. */
FR_NOINLINE static fk_frac highlight(fk_hit *h, const fk_unit lu, uint16_t n)
{
    fk_frac hn = fk_half(h, lu);
    if (hn <= 0) return 0;
    return fk_pow(hn > FK_HALF_ONE ? FK_HALF_ONE : hn, n);
}
#endif

/* Shades the hit of sphere k at key (the kernel's root) on the ray. */
FR_NOINLINE static void shade_hit(fr_renderer *r, int i, int k, bool inner, fk_key key,
                      const fk_ray *ray, uint8_t out[3])
{
    const fr_scene *s = r->scene;
    const fr_sphere *sp = &s->spheres[k];
    int c;
#if FR_FEATURE_DIFFUSE
    fk_hit h;
    fk_acc acc;
    bool shiny = (r->fx & FR_FX_HIGHLIGHTS) && sp->ks != 0;
    int l;

    if (!(r->fx & FR_FX_DIFFUSE)) {
        FR_PROBE_FLAT(i, k, inner);
        for (c = 0; c < 3; c++) out[c] = sp->color[c];
        return;
    }
    fk_hit_at(s, &r->frame, &r->prep[k], sp, &r->row[k], inner, key, ray, &h);
    fk_acc_init(&acc, s, sp, &r->prep[k]);
    FR_PROBE_HIT(i, k, inner, &h);

    for (l = 0; l < s->nlights; l++) {
        fk_frac fctr;
        fk_unit lu;
        bool lit = true;
        fctr = fk_light(s, &r->frame, &h, l, lu);
        if (fctr <= 0) {                  /* max(0, N.L) = 0: no term */
            FR_PROBE_LIGHT(i, l, fctr, true, 0);
            continue;
        }
        if (fctr > FK_ONE) fctr = FK_ONE;
#if FR_FEATURE_SHADOWS
#if FK_HIT_FAR
        /* (a sphere no other is near enough the light to shadow needs no test) */
        if ((r->fx & FR_FX_SHADOWS) && !fk_hit_clear(&r->frame, l, k, inner))
            lit = !hit_blocked(r, l, &h, k);
#else
        if (r->fx & FR_FX_SHADOWS) {
            fk_seg g;
            int32_t qz = fk_hit_floor_z(&h);
            fk_seg_from_hit(&g, s, &r->frame, &h, l);
            if (qz + 2 >= s->lights[l][2] || qz - 1 < 0)   /* not below the light */
                lit = !segment_blocked(r, l, &g, k, r->by_x0, s->nspheres, NULL);
            else   /* p and its blockers all shade the plane point behind p: k's
                    * footprint (a kernel that rejects cheaply tests the row's
                    * candidates without the box) */
                lit = !segment_blocked(r, l, &g, k, r->sp_cand[l], r->n_sp[l],
                                       FK_NO_LIGHT_BOX ? NULL : &r->light_box[l][k]);
        }
#endif
#endif
        fk_acc_diffuse(&acc, lit, fctr);
        FR_PROBE_LIGHT(i, l, fctr, lit, 0);
#if FR_FEATURE_HIGHLIGHTS
        if (lit && shiny && !fk_hl_cone_zero(&h, l)) {
            fk_frac hf = highlight(&h, lu, sp->n);
            if (hf > 0) {
                fk_acc_spec(&acc, hf);
                FR_PROBE_LIGHT(i, l, fctr, lit, hf);
                continue;
            }
        }
#else
        (void)shiny;
#endif
    }
    fk_acc_out(&acc, out);
#else
    (void)r; (void)i; (void)inner; (void)key; (void)ray;
    for (c = 0; c < 3; c++) out[c] = sp->color[c];
#endif
}

/* The sweep over a row's plane-point candidates for one light: [start, next)
 * holds those whose footprint starts by the current pixel; ones that ended are
 * moved before start as they are met. */
typedef struct {
    uint16_t start[FR_MAX_LIGHTS], next[FR_MAX_LIGHTS];
} fr_bg_sweep;

#if FR_USE_RUNS
/* The kernel's set-up of row j's g for light l and sphere q over the
 * footprint's pixels [x0, x1]. Out of line, as is bg_run_start: their wide
 * temporaries stay off the stack of the per-pixel path and of the walk. */
FR_NOINLINE static bool run_setup(const fr_scene *s, int l, int q, int x0, int x1, uint16_t j,
                                  fk_run *g)
{
    return fk_run_setup(s->lights[l], &s->spheres[q], x0, x1, j, g);
}

/* Footprint q's run of shadowed plane pixels on row j (fr_run.h), or
 * FK_RUN_NONE where the kernel's set-up refuses the row: then its pixels
 * keep the segment test */
FR_NOINLINE static void bg_run_start(fr_renderer *r, int l, int q, uint16_t j)
{
    const fr_scene *s = r->scene;
    const fr_box *b = &r->light_box[l][q];
    int x0 = b->x0 < 0 ? 0 : b->x0, x1 = b->x1 < (int)s->width ? b->x1 : (int)s->width - 1;
    fk_run g;
    if (run_setup(s, l, q, x0, x1, j, &g)) fk_run_find(&g, x0, x1, &r->run_lo[l][q], &r->run_hi[l][q]);
    else r->run_lo[l][q] = FK_RUN_NONE;
}
#endif

#if FR_FEATURE_SHADOWS
/* Is plane pixel (i, j) shadowed from light l by one of the n spheres cand[]?
 * Out of line: the segment is not on the stack while a run is set up. */
FR_NOINLINE static bool bg_blocked(const fr_renderer *r, int l, uint16_t i, uint16_t j,
                                   const fr_sidx *cand, int n)
{
    fk_seg g;
    fk_seg_from_bg(&g, r->scene, &r->frame, l, i, j);
    return segment_blocked(r, l, &g, -1, cand, n, NULL);
}
#endif

FR_NOINLINE static void shade_background(fr_renderer *r, uint16_t i, uint16_t j,
                                         fr_bg_sweep *sw, uint8_t out[3])
{
    int lit = r->scene->nlights, c;
#if FR_FEATURE_SHADOWS
    if (r->fx & FR_FX_SHADOWS) {
        const fr_scene *s = r->scene;
        const fr_sidx *cand_n;
#if FR_USE_RUNS
        fr_sidx unstated[FR_MAX_SPHERES];
        int n_unstated = 0;
#endif
        int l;
        lit = 0;
        for (l = 0; l < s->nlights; l++) {
            fr_sidx *cand = r->bg_cand[l];
            int k, n;
            bool blocked = false;
            while (sw->next[l] < r->n_bg[l] && r->light_box[l][cand[sw->next[l]]].x0 <= (int)i) {
#if FR_USE_RUNS
                /* a footprint that starts: its run on this row (over all of its
                 * pixels, whichever pixel met it first) */
                bg_run_start(r, l, cand[sw->next[l]], j);
#endif
                sw->next[l]++;
            }
            /* one pass: footprints that ended move before start (as met: one
             * left behind by the early exit has no pixel here); with runs,
             * those with a run answer by two compares, the others need the
             * segment */
            for (k = sw->start[l]; k < sw->next[l] && !blocked; k++) {
                fr_sidx q = cand[k];
                if (r->light_box[l][q].x1 < (int)i) {   /* its footprint ended */
                    cand[k] = cand[sw->start[l]];
                    cand[sw->start[l]++] = q;
                    continue;
                }
#if FR_USE_RUNS
                if (r->run_lo[l][q] == FK_RUN_NONE) unstated[n_unstated++] = q;
                else blocked = (int)i >= r->run_lo[l][q] && (int)i <= r->run_hi[l][q];
#endif
            }
#if FR_USE_RUNS
            cand_n = unstated;
            n = n_unstated;
            n_unstated = 0;
#else
            /* without runs, every footprint under way needs the segment */
            n = sw->next[l] - sw->start[l];
            cand_n = cand + sw->start[l];
#endif
            /* no footprint left to ask: lit, without building a segment */
            if (!blocked && n > 0) blocked = bg_blocked(r, l, i, j, cand_n, n);
            if (!blocked) lit++;
        }
        FR_PROBE_BG(i, lit);
    }
#else
    (void)i; (void)j; (void)sw;
#endif
    for (c = 0; c < 3; c++) out[c] = r->bg[lit][c];
}

/* out of line: its wide temporaries stay off the frame of the pixel loop,
 * which is on the deepest call path (the shadow tests under shade_hit) */
FR_NOINLINE static void row_start(fr_renderer *r, int k, const fk_ray *ray)
{
    fk_row_start(&r->prep[k], &r->row[k], ray);
}

/* Does sphere k's hit at key win over best's? The nearest wins; ties keep the
 * lower index. */
FR_ALWAYS_INLINE bool nearer(fk_key key, int k, fk_key best_key, int best)
{
    return key < best_key || (key == best_key && k < best);
}

#if FR_FLAT_NO_ROOT && FK_FLAT_CLASS
/* The sphere a flat pixel shows, from the n > 1 active spheres (all with
 * boxes over it), as 2 k + inner, or -1: a flat colour needs no depth until a second
 * sphere hits, so keys are taken from there on, the first's from what
 * fk_pixel_flat kept. Out of line, and the active count by value: the row
 * loop's locals stay in registers for lit pixels. */
FR_NOINLINE static int flat_pick(fr_renderer *r, int n, const fk_ray *ray)
{
    int q, best = -1, best_hit = 0;
    bool keyed = false;
    fk_key best_key = 0;
    fk_back first, b;
    for (q = 0; q < n; q++) {
        int k = r->active[q], hit;
        fk_key key = 0;
        if (keyed) hit = fk_pixel(&r->prep[k], &r->row[k], ray, &key);
        else {
            hit = fk_pixel_flat(&r->prep[k], &r->row[k], ray, best < 0 ? &first : &b);
            if (!hit) continue;
            if (best < 0) {
                best = k;
                best_hit = hit;
                continue;
            }
            best_key = fk_key_back(&first, &r->prep[best], ray, best_hit);
            key = fk_key_back(&b, &r->prep[k], ray, hit);
            keyed = true;
        }
        if (hit && nearer(key, k, best_key, best)) {
            best = k;
            best_key = key;
            best_hit = hit;
        }
    }
    return best < 0 ? -1 : 2 * best + (best_hit == 2);
}
#endif

/* the left edge of sphere by_x0[next], FR_BOX_MAX past the last */
FR_INLINE int next_edge(const fr_renderer *r, const fr_scene *s, int next)
{
    return next < s->nspheres ? r->view_box[r->by_x0[next]].x0 : FR_BOX_MAX;
}

int fr_render_row(fr_renderer *r, uint16_t j, uint8_t *rgb)
{
    const fr_scene *s = r->scene;
    fk_ray ray;
    int i;
    int next = 0, nact = 0;
    int next_x0;   /* the left edge of sphere by_x0[next], kept: read at every pixel */
    fr_bg_sweep sweep;
    /* the pipeline of this frame, decided once: not per pixel inside the loop */
    const bool lighting = (r->fx & FR_FX_DIFFUSE) != 0;
    const bool shadows = (r->fx & FR_FX_SHADOWS) != 0;
    if (s == NULL) return FR_ERR_NOSCENE;
    if (j >= s->height) return FR_ERR_RANGE;

    fk_ray_row(s, &r->frame, j, &ray);
#if FR_FEATURE_SHADOWS
    if (shadows) {
        memset(&sweep, 0, sizeof sweep);
        shadow_row_setup(r, j);
    }
#endif

    next_x0 = next_edge(r, s, 0);
    for (i = 0; i < s->width; i++) {
        int best = -1, q;
        bool best_inner = false;
        fk_key best_key = 0;
        uint8_t *px = rgb + 3 * i;
        const uint8_t *col;
        /* spheres whose box starts by this pixel join the active set */
        while (next_x0 <= i) {
            int k = r->by_x0[next++];
            const fr_box *b = &r->view_box[k];
            next_x0 = next_edge(r, s, next);
            if (b->y0 <= (int)j && (int)j <= b->y1 && b->x1 >= i) {
                row_start(r, k, &ray);
                r->active[nact++] = (fr_sidx)k;
            }
        }
#if FR_FLAT_NO_ROOT && FK_FLAT_CLASS
        /* a flat pixel needs no depth until a second sphere hits: one box, by
         * its class alone; more, by flat_pick (lit pixels: the loop below) */
        if (!lighting) {
            int hit = 0;
            for (q = 0; q < nact; q++)            /* boxes that ended leave */
                if (r->view_box[r->active[q]].x1 < i) r->active[q--] = r->active[--nact];
            if (nact == 1) {                      /* its class alone */
                hit = fk_pixel_flat(&r->prep[r->active[0]], &r->row[r->active[0]], &ray, NULL);
                best = r->active[0];
            } else if (nact > 1) {
                int pick = flat_pick(r, nact, &ray);
                hit = pick < 0 ? 0 : 1 + (pick & 1);
                best = pick >> 1;
            }
            if (!hit) best = -1;
            best_inner = hit == 2;
        } else
#endif
        for (q = 0; q < nact; q++) {
            int k = r->active[q], hit;
            fk_key key = 0;
            if (r->view_box[k].x1 < i) {          /* its box has ended */
                r->active[q--] = r->active[--nact];
                continue;
            }
            hit = fk_pixel(&r->prep[k], &r->row[k], &ray, &key);
            if (hit && (best < 0 || nearer(key, k, best_key, best))) {
                best = k;
                best_key = key;
                best_inner = hit == 2;
            }
        }
        /* flat spheres and an unshadowed plane need no call at all (three
         * bytes by hand: memcpy is a call on the small boards) */
        if (best >= 0 && lighting) {
            shade_hit(r, i, best, best_inner, best_key, &ray, px);
        } else if (best < 0 && shadows) {
            shade_background(r, (uint16_t)i, j, &sweep, px);
        } else {
            if (best >= 0) {
                col = s->spheres[best].color;
                FR_PROBE_FLAT(i, best, best_inner);
            } else {
                col = r->bg[s->nlights];
            }
#if defined(__AVR__)
            memcpy(px, col, 3);   /* flash first */
#else
            px[0] = col[0];
            px[1] = col[1];
            px[2] = col[2];
#endif
        }
        fk_ray_next(&ray);
    }
    return FR_OK;
}
