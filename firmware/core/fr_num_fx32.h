/* fr_num_fx32.h - the fx32 kernel: every operation on 32-bit words (16x16
 * and 32x32 products, shifts, adds; no int64, no division per pixel or per
 * hit), for the Cortex-M0 and 8-bit parts, written in fr_fixed.h's 32-bit
 * and two-word arithmetic. F = FR_FX32_FRAC (8..14) is the build parameter:
 * the fraction bits of every unit vector and shading factor, and (plus one)
 * the bits a normalised discriminant keeps. How visibility, the normal, the
 * shadow segments and the plane runs are computed without wide words, and
 * their bounds: docs/numerics.md, "fx32". */
#ifndef FR_NUM_FX32_H
#define FR_NUM_FX32_H

#include "fr_scene.h"

#if FR_FX32_FRAC < 8 || FR_FX32_FRAC > 14
#error "FR_FX32_FRAC must be 8..14 (a product of two Q.F unit components must fit 29 bits)"
#endif

#define FK_F FR_FX32_FRAC
#define FK_STR2(x) #x
#define FK_STR(x) FK_STR2(x)
#define FR_PROFILE_NAME "fx32-" FK_STR(FR_FX32_FRAC)
#define FK_ONE ((int32_t)1 << FK_F)
#define FK_CONE ((int32_t)FR_COORD_ONE)
#define FK_RW (FK_F + 1)                      /* bits of a reduced w component */
#define FK_HALF_ONE ((int32_t)1 << 15)        /* fk_half, fk_pow: Q.15 whatever F */
#define FK_EPS ((int32_t)FR_COORD_ONE / 256)  /* the segments' epsilon, coordinates */
#define FK_NOTWIN 0xFFu

/* capabilities (fr_num.h): the segment test rejects cheaply, so a sphere hit
 * does not project its point from the light (64-bit divisions) to cull; plane
 * shadows by runs (below) */
#define FK_NO_LIGHT_BOX 1
#define FK_PLANE_RUNS 1
#define FK_FLAT_CLASS 1
#define FK_HIT_FAR 0

typedef int32_t fk_key;       /* root numerator, frame units (Q.(12 - qs) world^2) */
typedef int32_t fk_frac;      /* Q.F */
typedef int16_t fk_unit[3];   /* Q.F */

typedef struct {
    uint8_t qs;               /* primary quantities in Q.(12 - qs) world units^2 */
    uint8_t ba;               /* bits of the largest a = |d|^2 in those units */
    uint8_t sd;               /* d >> sd fits 14 bits (the hit's normal) */
    uint8_t sc;               /* any segment's a - C >> sc fits 15 bits (coarse test) */
} fk_frame;

typedef struct {
    int32_t mw[3];            /* VP - C, coordinate format */
    int32_t mq[3];            /* the same in frame units: w and b' steps per pixel */
    int32_t c;                /* |m|^2 - R^2, frame units */
    int32_t wb;               /* |w_k| <= wb on any hit, the row's drift included */
    uint32_t dw;              /* how far the row's drift can move the reduced lhs - rhs */
    int32_t r2g;              /* R^2 in frame units times 2^(2 g), below 2^28 */
    int32_t r2s;              /* R^2 shifted for the discriminant, from R exactly */
    uint8_t qs, s2, xa, g;    /* frame shift, w and a reductions, r2g's extra bits */
    uint8_t simple;           /* viewer outside, sphere within 0 < z < VP.z: outer hits only */
    uint8_t twin;             /* lowest index of a sphere with the same centre and radius */
    uint8_t rk;               /* R >> rk fits 16 bits (the hit point R N) */
} fk_prep;

typedef struct {
    int32_t wy, wz, b, a;     /* w.y, w.z, b', a at the current pixel, frame units */
    int32_t wx;               /* constant along the row */
    uint32_t lx;              /* (w.x >> s2)^2, or more than any rhs when |w.x| > wb */
} fk_row;

typedef struct {
    int32_t d[3];             /* P1 - VP, coordinate format (exact) */
    int32_t da;               /* a's step to the next pixel, frame units: the same for every sphere */
    uint8_t qs;               /* the frame's shift */
} fk_ray;

typedef struct {
    int32_t p[3], rel[3];     /* p and p - C, coordinate format */
    int32_t llen;             /* |L - p| of the last fk_light, coordinates */
    fk_unit n, vu, lu;        /* normal (reversed inside), unit(VP - p), unit(L - p) */
    fk_frac nl;               /* N.L of the last fk_light */
    bool have_v, inner;
    const fk_prep *pp;
} fk_hit;

typedef struct {
    int32_t a[3];             /* origin, coordinates */
    int32_t len;              /* |far end - origin| */
    const int32_t *far;       /* the far end (a light), until u is made */
    fk_unit u;                /* unit(far end - origin), Q.F, made when first needed */
    uint16_t i, j;            /* a plane point's pixel, until a is made */
    uint8_t twin, have_u, sc; /* have_u: 0 none, 1 u and len, 2 a plane point's
                               * d reduced in u, |d|^2 in len (fk_seg_hits) */
} fk_seg;

typedef struct {
    uint32_t acc[3], lit[3], ks;   /* 255*Cp in Q.8 */
    uint32_t sd8;                  /* shadowed diffuse strength, Q.8 (dark terms made when met) */
} fk_acc;

/* Unit vector of v in Q.F (|v_i| < 2^31); returns |v| (to 2^-15 relative,
 * saturating at 2^31 - 1). The largest component is brought into
 * [2^14, 2^15), so the sum of squares fits 32 bits. */
FR_ALWAYS_INLINE int32_t fk_unit_c(uint32_t m, uint32_t y, unsigned e, int32_t sign)
{
    int32_t c = e ? (int32_t)fr_shr32(FR_MUL16U(m, y) + ((uint32_t)1 << (29 - FK_F)), 30 - FK_F)
                  : (int32_t)fr_shr32(FR_MUL16U(m, y) + ((uint32_t)1 << (30 - FK_F)), 31 - FK_F);
    if (c > FK_ONE) c = FK_ONE;
    return sign < 0 ? -c : c;
}

FR_ALWAYS_INLINE int32_t fk_unit3_len(const int32_t v[3], int16_t out[3], bool want_len)
{
    uint32_t m0 = (uint32_t)fr_abs32(v[0]), m1 = (uint32_t)fr_abs32(v[1]),
             m2 = (uint32_t)fr_abs32(v[2]), top, S, y, len;
    unsigned b, e = 0;
    int sh;
    top = m0 > m1 ? m0 : m1;
    if (m2 > top) top = m2;
    if (top == 0) { out[0] = out[1] = out[2] = 0; return 0; }
    b = fr_bits32(top);
    sh = (int)b - 15;
    if (sh > 0) { m0 = fr_shr32(m0, (unsigned)sh); m1 = fr_shr32(m1, (unsigned)sh);
                  m2 = fr_shr32(m2, (unsigned)sh); }
    else if (sh < 0) { m0 = fr_shl32(m0, (unsigned)-sh); m1 = fr_shl32(m1, (unsigned)-sh);
                       m2 = fr_shl32(m2, (unsigned)-sh); }
    S = FR_MUL16U(m0, m0) + FR_MUL16U(m1, m1) + FR_MUL16U(m2, m2);   /* [2^28, 3 2^30] */
    if (S < ((uint32_t)1 << 30)) { S <<= 2; e = 1; }
    y = fr_rsqrt_p15(S);                             /* 2^31 / sqrt(S'): 1/|m| = y 2^e / 2^31 */
    out[0] = (int16_t)fk_unit_c(m0, y, e, v[0]);
    out[1] = (int16_t)fk_unit_c(m1, y, e, v[1]);
    out[2] = (int16_t)fk_unit_c(m2, y, e, v[2]);
    if (!want_len) return 0;
    len = fr_shr32(FR_MUL16U(S >> 16, y), 15);         /* sqrt(S') = |m| 2^e */
    sh -= (int)e;
    if (sh >= 0) {
        if (sh > 0 && len >= fr_shl32(1u, 31u - (unsigned)sh)) return INT32_MAX;
        return (int32_t)fr_shl32(len, (unsigned)sh);
    }
    return (int32_t)((fr_shr32(len, (unsigned)(-sh - 1)) + 1u) >> 1);
}

FR_INLINE int32_t fk_unit3(const int32_t v[3], int16_t out[3])
{
    return fk_unit3_len(v, out, true);
}

/* the unit vector alone (the normal, the view): no length. The Uno's flash
 * has no room for a second copy, so there it is fk_unit3's. */
FR_INLINE void fk_unit3_dir(const int32_t v[3], int16_t out[3])
{
#if defined(__AVR__)
    (void)fk_unit3(v, out);
#else
    (void)fk_unit3_len(v, out, false);
#endif
}

/* a pixel index in coordinates (i * 4096, i < 4096): a 16-bit shift and a byte
 * move rather than a 32-bit shift loop on the AVR */
#if FR_COORD_FRAC != 12
#error "fk_coord assumes Q.12 coordinates"
#endif
FR_ALWAYS_INLINE int32_t fk_coord(uint16_t i) { return (int32_t)((uint32_t)(uint16_t)((unsigned)i << 4) << 8); }

FR_ALWAYS_INLINE int32_t fk_dotu(const int16_t a[3], const int16_t b[3])
{
    return fr_rsr32_away(FR_MUL16S(a[0], b[0]) + FR_MUL16S(a[1], b[1]) + FR_MUL16S(a[2], b[2]), FK_F);
}

/* ---- frame and sphere set-up ---------------------------------------------- */

FR_INLINE void fk_frame_init(const fr_scene *s, fk_frame *f)
{
    /* the rays' largest components over the image (at its corners) */
    int32_t dx = fr_max32(fr_abs32(s->viewer[0]),
                        fr_abs32((int32_t)(s->width - 1) * FK_CONE - s->viewer[0]));
    int32_t dy = fr_max32(fr_abs32(s->viewer[1]),
                        fr_abs32((int32_t)(s->height - 1) * FK_CONE - s->viewer[1]));
    int32_t dz = fr_abs32(s->viewer[2]);
    int32_t mb = 0, amax;
    int bd, bm, q, i, k;
    for (i = 0; i < s->nspheres; i++) {
        const fr_sphere *sp = &s->spheres[i];
        mb = fr_max32(mb, sp->radius);
        for (k = 0; k < 3; k++) mb = fr_max32(mb, fr_abs32(s->viewer[k] - sp->center[k]));
    }
    bd = (int)fr_bits32((uint32_t)fr_max32(fr_max32(dx, dy), dz));
    bm = (int)fr_bits32((uint32_t)mb);
    /* products of two of m, d (Q.24, < 2^(bm+bd)) then sit below 2^28 in
     * Q.(12-qs): sums of three (a, b', c, |m|^2) below 3 2^28, and the hit
     * tests' a + b', b' + c below 1.5 2^30 (fk_pixel) */
    q = bm + bd - 40;
    if (2 * bd - 40 > q) q = 2 * bd - 40;
    if (2 * bm - 40 > q) q = 2 * bm - 40;
    if (q < 0) q = 0;
    f->qs = (uint8_t)q;
    amax = fr_mul32_rsr_away(dx, dx, 12 + (unsigned)q) + fr_mul32_rsr_away(dy, dy, 12 + (unsigned)q) +
           fr_mul32_rsr_away(dz, dz, 12 + (unsigned)q);
    f->ba = (uint8_t)fr_bits32((uint32_t)amax);
    f->sd = (uint8_t)(bd > 14 ? bd - 14 : 0);
    /* every segment's origin and every centre lie within `big` of 0 (points on
     * spheres, on the image, lights), so |a - C| < 2 big */
    {
        int32_t big = fr_max32(fr_max32(dx, dy), dz), t;
        unsigned bb;
        big = fr_max32(big, fr_max32((int32_t)s->width, (int32_t)s->height) * FK_CONE);
        for (i = 0; i < s->nlights; i++)
            for (k = 0; k < 3; k++) big = fr_max32(big, fr_abs32(s->lights[i][k]));
        for (i = 0; i < s->nspheres; i++)
            for (k = 0; k < 3; k++) {
                t = fr_abs32(s->spheres[i].center[k]) + s->spheres[i].radius;
                big = fr_max32(big, t);
            }
        bb = fr_bits32((uint32_t)big) + 1;
        f->sc = (uint8_t)(bb > 15 ? bb - 15 : 0);
    }
}

FR_INLINE void fk_prep_sphere(const fr_scene *s, const fk_frame *f, const fr_sphere *sp,
                              fk_prep *p)
{
    unsigned q = f->qs, sq = 12 + f->qs, ba = f->ba, br2;
    int32_t r = sp->radius, r2, mm = 0;
    uint32_t rmax;
    int k, t, y, idx = (int)(sp - s->spheres), j;
    for (k = 0; k < 3; k++) {
        p->mw[k] = s->viewer[k] - sp->center[k];
        p->mq[k] = fr_rsr32_away(p->mw[k], q);
        mm += fr_mul32_rsr_away(p->mw[k], p->mw[k], sq);
    }
    r2 = fr_mul32_rsr_away(r, r, sq);
    p->c = mm - r2;
    p->qs = (uint8_t)q;
    /* |w|^2 <= a R^2 < 2^(ba + br2) on a hit: (w >> s2)^2 < 2^(2 RW) */
    br2 = fr_bits32((uint32_t)r2);
    t = (int)(ba + br2) - 2 * FK_RW;
    p->s2 = (uint8_t)(t > 0 ? (t + 1) / 2 : 0);
    /* a >> xa < 2^RW (< 2^16 with room for drift), so R^2 keeps RW bits too */
    p->xa = (uint8_t)(ba > FK_RW ? ba - FK_RW : 0);
    t = (int)(br2 + p->xa) - 16;                  /* ... and R^2 >> (2 s2 - xa) < 2^16 */
    if (t > 2 * (int)p->s2) p->s2 = (uint8_t)((t + 1) / 2);
    y = 2 * (int)p->s2 - (int)p->xa;
    /* R^2 / 2^(12 + qs + y) straight from R, not from the rounded r2: a small
     * sphere keeps RW bits whatever the frame's qs */
    t = (int)sq + y;
    p->r2s = t >= 0 ? fr_mul32_rsr_away(r, r, (unsigned)t) : fr_shl32s(fr_mul32_rsr_away(r, r, 0), (unsigned)-t);
    /* for the tangent decision: R^2 with 2 g more fraction bits, below 2^28 */
    t = (28 - (int)br2) / 2;
    if (t > (int)sq / 2) t = (int)sq / 2;
    if (t < 0) t = 0;
    p->g = (uint8_t)t;
    p->r2g = fr_mul32_rsr_away(r, r, sq - 2u * (unsigned)t);
    rmax = FR_MUL16U((((uint32_t)1 << ba) - 1u) >> p->xa, p->r2s);
    {
        /* w.y, w.z and a are stepped by rounded steps (qs > 0): after up to
         * width steps each is off by at most dr frame units, so the reduced
         * |w|^2 moves by at most 4 (sqrt(rmax) + 2) dr' + 2 dr'^2 and a R^2 by
         * (dr >> xa + 1) r2s; the tangent window takes that in (fk_pixel) */
        uint32_t sr = fr_sqrt_p15(rmax) + 2u;
        uint32_t dr = q ? ((uint32_t)s->width + 1u) / 2u + 1u : 0u, d2 = fr_shr32(dr, p->s2) + 1u;
        p->wb = fr_shl32s((int32_t)sr, p->s2) + (int32_t)dr;
        p->dw = q ? 4u * sr * d2 + 2u * d2 * d2 + (fr_shr32(dr, p->xa) + 1u) * (uint32_t)p->r2s : 0u;
    }
    p->simple = (uint8_t)(p->c > 0 && sp->center[2] - r > 0 &&
                          sp->center[2] + r < s->viewer[2]);
    p->twin = (uint8_t)idx;
    {
        unsigned rb = fr_bits32((uint32_t)r);
        p->rk = (uint8_t)(rb > 16 ? rb - 16 : 0);
    }
    for (j = 0; j < idx; j++) {
        const fr_sphere *o = &s->spheres[j];
        if (o->radius == r && o->center[0] == sp->center[0] &&
            o->center[1] == sp->center[1] && o->center[2] == sp->center[2]) {
            p->twin = (uint8_t)j;
            break;
        }
    }
}

/* ---- primary rays --------------------------------------------------------- */

FR_INLINE void fk_ray_row(const fr_scene *s, const fk_frame *f, uint16_t j, fk_ray *r)
{
    r->d[0] = -s->viewer[0];
    r->d[1] = (int32_t)j * FK_CONE - s->viewer[1];
    r->d[2] = -s->viewer[2];
    r->qs = f->qs;
    r->da = fr_rsr32_away(2 * r->d[0] + FK_CONE, f->qs);
}

FR_INLINE void fk_ray_next(fk_ray *r)
{
    r->d[0] += FK_CONE;
    r->da = fr_rsr32_away(2 * r->d[0] + FK_CONE, r->qs);
}

/* w.y, w.z and a = |d|^2 at ray d, from two-word products (no drift) */
FR_INLINE void fk_w_at(const fk_prep *p, const int32_t *d, int32_t *wy, int32_t *wz, int32_t *a)
{
    unsigned sq = 12u + p->qs;
    const int32_t *m = p->mw;
    *wy = fr_mul32_rsr_away(m[2], d[0], sq) - fr_mul32_rsr_away(m[0], d[2], sq);
    *wz = fr_mul32_rsr_away(m[0], d[1], sq) - fr_mul32_rsr_away(m[1], d[0], sq);
    *a = fr_mul32_rsr_away(d[0], d[0], sq) + fr_mul32_rsr_away(d[1], d[1], sq) + fr_mul32_rsr_away(d[2], d[2], sq);
}

FR_INLINE void fk_row_start(const fk_prep *p, fk_row *st, const fk_ray *r)
{
    unsigned sq = 12u + p->qs;
    const int32_t *m = p->mw, *d = r->d;
    st->wx = fr_mul32_rsr_away(m[1], d[2], sq) - fr_mul32_rsr_away(m[2], d[1], sq);
    fk_w_at(p, d, &st->wy, &st->wz, &st->a);
    st->b = fr_mul32_rsr_away(m[0], d[0], sq) + fr_mul32_rsr_away(m[1], d[1], sq) + fr_mul32_rsr_away(m[2], d[2], sq);
    if (fr_abs32(st->wx) > p->wb) st->lx = UINT32_MAX;
    else {
        int32_t ws = fr_abs32(fr_rsr32_away(st->wx, p->s2));
        st->lx = FR_MUL16U(ws, ws);
    }
}

/* |w|^2 2^(2g) <= a R^2 2^(2g), frame units, in two-word products */
FR_INLINE bool fk_tangent_hit(const fk_prep *p, int32_t wx, int32_t wy, int32_t wz, int32_t a)
{
    uint32_t ah, al, h, l, wh = 0, wl = 0, t;
    unsigned g2 = 2u * p->g;
    int32_t w[3];
    int k;
    w[0] = wx; w[1] = wy; w[2] = wz;
    fr_umul32_w2((uint32_t)a, (uint32_t)p->r2g, &ah, &al);
    for (k = 0; k < 3; k++) {
        uint32_t m = (uint32_t)fr_abs32(w[k]);
        fr_umul32_w2(m, m, &h, &l);
        t = wl + l;
        wh += h + (t < l ? 1u : 0u);
        wl = t;
    }
    if (g2) {
        wh = fr_shl32(wh, g2) | fr_shr32(wl, 32u - g2);
        wl = fr_shl32(wl, g2);
    }
    return wh < ah || (wh == ah && wl <= al);
}

/* Classifies the current pixel for one sphere (0 none, 1 outer, 2 inner; the
 * root numerator in *key where want) and steps the row state to the next
 * pixel. */
FR_ALWAYS_INLINE int fk_classify(const fk_prep *p, fk_row *st, const fk_ray *r, fk_key *key,
                                 bool want)
{
    int32_t wy = st->wy, wz = st->wz, b = st->b, a = st->a, sq, num, ws;
    uint32_t lhs, rhs, tol;
    int hit;
    st->wy = wy + p->mq[2];
    st->wz = wz - p->mq[1];
    st->b = b + p->mq[0];
    st->a = a + r->da;                   /* p->qs is the frame's: the ray's step */
    rhs = FR_MUL16U(fr_shr32((uint32_t)a, p->xa), p->r2s);
    /* the reduction's rounding and the row's drift (rhs < 2^31, dw < 2^30:
     * rhs + tol does not wrap) */
    tol = fr_shr32(rhs, FK_RW - 3) + ((uint32_t)4 << FK_RW) + p->dw;
    lhs = st->lx;
    /* w.x alone past rhs is a miss only beyond the rounding: a ray within it
     * of tangency is decided below, whichever component carries |w| */
    if (lhs > rhs + tol || fr_abs32(wy) > p->wb || fr_abs32(wz) > p->wb) return 0;
    ws = fr_abs32(fr_rsr32_away(wy, p->s2));
    lhs += FR_MUL16U(ws, ws);
    ws = fr_abs32(fr_rsr32_away(wz, p->s2));
    lhs += FR_MUL16U(ws, ws);
    /* within the reduction's rounding and the drift of tangency, decide on the
     * unreduced a R^2 - |w|^2 in two words, w and a formed afresh at this ray
     * (a few pixels along each silhouette) */
    if ((lhs > rhs ? lhs - rhs : rhs - lhs) <= tol) {
        int32_t ey, ez, ea;
        fk_w_at(p, r->d, &ey, &ez, &ea);
        if (!fk_tangent_hit(p, st->wx, ey, ez, ea)) return 0;
        if (lhs > rhs) lhs = rhs;
    } else if (lhs > rhs) return 0;
    if (p->simple) hit = 1;
    else {
        /* g(1) = a + 2 b' + c = (a + b') + (b' + c) may not fit a word: its sign
         * is that of comparing the two halves (each below 1.5 2^30) */
        int32_t c = p->c, ab = a + b, nbc = -(b + c);
        hit = 0;
        if (c > 0 && b < 0 && (ab <= nbc || ab >= 0)) hit = 1;
        else if ((c < 0 || b < 0) && ab >= nbc && ab >= 0) hit = 2;
        if (!hit) return 0;
    }
    if (!want) return hit;   /* the class alone: no root */
    sq = fr_shl32s((int32_t)fr_sqrt_p15(rhs - lhs), p->s2);     /* sqrt(D), frame units */
    num = hit == 1 ? -b - sq : -b + sq;
    if (num < 0) num = 0;
    if (num > a) num = a;
    *key = num;
    return hit;
}

FR_INLINE int fk_pixel(const fk_prep *p, fk_row *st, const fk_ray *r, fk_key *key)
{
    return fk_classify(p, st, r, key, true);
}

#if FR_FLAT_NO_ROOT
typedef struct { fk_row st; } fk_back;   /* the row state before the step */

/* the class is decided before the root: none taken */
FR_INLINE int fk_pixel_flat(const fk_prep *p, fk_row *st, const fk_ray *r, fk_back *b)
{
    if (b) b->st = *st;
    return fk_classify(p, st, r, NULL, false);
}

/* the key: the pixel classified again from the saved state, with the root */
FR_INLINE fk_key fk_key_back(const fk_back *b, const fk_prep *p, const fk_ray *r, int hit)
{
    fk_row st = b->st;
    fk_key key = 0;
    (void)hit;
    (void)fk_classify(p, &st, r, &key, true);
    return key;
}
#endif

/* ---- the hit ------------------------------------------------------------ */

/* R N in coordinates: R reduced to 16 bits, one product per component */
FR_ALWAYS_INLINE int32_t fk_rmul(int32_t r16, unsigned rk, int16_t n)
{
    int32_t x = r16 * n;
    return rk <= FK_F ? fr_rsr32_away(x, FK_F - rk) : fr_shl32s(x, rk - FK_F);
}

/* The normal without a division: with w = m x d at this pixel,
 * (p - C) a = d x w -+ sqrt(D) d (outer, inner), formed from w reduced as in
 * fk_pixel, sqrt(D) and d reduced to 14 bits; the hit point is C + R N. */
FR_INLINE void fk_hit_at(const fr_scene *s, const fk_frame *f, const fk_prep *pp,
                         const fr_sphere *sp, const fk_row *st, bool inner, fk_key key,
                         const fk_ray *r, fk_hit *h)
{
    int32_t wx = fr_rsr32_away(st->wx, pp->s2), wy = fr_rsr32_away(st->wy - pp->mq[2], pp->s2),
            wz = fr_rsr32_away(st->wz + pp->mq[1], pp->s2);
    int32_t a = st->a - r->da;
    int32_t dx = fr_rsr32_away(r->d[0], f->sd), dy = fr_rsr32_away(r->d[1], f->sd),
            dz = fr_rsr32_away(r->d[2], f->sd), sq, v[3], r16;
    unsigned rk = pp->rk;
    int c;
    (void)s;
    /* fk_pixel's sqrt(D) << s2 is in the key, unless it clamped it */
    if (key > 0 && key < a) {
        int32_t b = st->b - pp->mq[0];
        sq = (int32_t)fr_shr32((uint32_t)(inner ? key + b : -b - key), pp->s2);
    } else {
        uint32_t lhs = FR_MUL16U(fr_abs32(wx), fr_abs32(wx)) + FR_MUL16U(fr_abs32(wy), fr_abs32(wy)) +
                       FR_MUL16U(fr_abs32(wz), fr_abs32(wz));
        uint32_t rhs = FR_MUL16U(fr_shr32((uint32_t)a, pp->xa), pp->r2s);
        sq = rhs > lhs ? (int32_t)fr_sqrt_p15(rhs - lhs) : 0;
    }
    if (inner) sq = -sq;
    v[0] = dy * wz - dz * wy - sq * dx;
    v[1] = dz * wx - dx * wz - sq * dy;
    v[2] = dx * wy - dy * wx - sq * dz;
    fk_unit3_dir(v, h->n);                                 /* outward */
    r16 = fr_rsr32_away(sp->radius, rk);
    for (c = 0; c < 3; c++) {
        h->rel[c] = fk_rmul(r16, rk, h->n[c]);             /* p - C = R N */
        h->p[c] = sp->center[c] + h->rel[c];
        if (inner) h->n[c] = (int16_t)-h->n[c];
    }
    h->have_v = false;
    h->inner = inner;
    h->pp = pp;
}

/* the hit point is in coordinates already */
FR_INLINE int32_t fk_hit_floor_z(const fk_hit *h) { return h->p[2]; }

FR_INLINE fk_frac fk_light(const fr_scene *s, const fk_frame *f, fk_hit *h, int l,
                           fk_unit lu)
{
    int32_t lv[3];
    int c;
    (void)f;
    for (c = 0; c < 3; c++) lv[c] = s->lights[l][c] - h->p[c];
    h->llen = fk_unit3(lv, h->lu);
    for (c = 0; c < 3; c++) lu[c] = h->lu[c];
    h->nl = fk_dotu(h->n, lu);
    return h->nl;
}

/* (a b - c d) cut from Q.2F to Q.14 and squared: one component of N x M */
FR_ALWAYS_INLINE uint32_t fk_cross_sq(int16_t a, int16_t b, int16_t c, int16_t d)
{
    uint32_t x = (uint32_t)fr_abs32(FR_MUL16S(a, b) - FR_MUL16S(c, d));
    x = (fr_shr32(x, 2 * FK_F - 15) + 1u) >> 1;
    return FR_MUL16U(x, x);
}

/* The highlight's cosine squared, (H.N)^2 with H along M = L + V, in Q.15
 * (FK_HALF_ONE). Each of N, L, V is a Q.F unit vector whose length is off by
 * up to sqrt 3 2^-(F+1), and a cosine formed as a dot product carries that
 * error in full, n times over on a highlight of exponent n (n = 200 at F = 12:
 * 3-7 levels). So the sine is formed instead: sin^2 = |N x M|^2 / |M|^2, the
 * cross product and |M|^2 exact. Its errors (the lengths, the
 * rsqrt's 2^-14, N x M cut to Q.14) are relative to sin^2, or 2^-15 of sin,
 * and sin is about n^-1/2 where x^n is steep, so they move x^n by a few 2^-14
 * of itself; what is left is the rounded vectors' directions
 * (docs/numerics.md, "fx32"). fk_half and fk_pow have one caller each
 * (fr_render.c's highlight): inlined there, they cost no call's register saves
 * on the AVR, which keeps uno4 within its 1.5 s. */
FR_ALWAYS_INLINE fk_frac fk_half(fk_hit *h, const fk_unit lu)
{
    int16_t m[3];
    uint32_t S = 0, y, sx = 0, P;
    unsigned e;
    int c, k;
    if (!h->have_v) {
        int32_t v[3];
        for (c = 0; c < 3; c++) v[c] = h->pp->mw[c] - h->rel[c];   /* VP - p */
        fk_unit3_dir(v, h->vu);
        h->have_v = true;
    }
    for (c = 0; c < 3; c++) {                        /* M and |M|^2, Q.F and Q.2F, exact */
#if FK_F > 13
        int32_t t = (int32_t)lu[c] + h->vu[c];       /* |M_c| <= 2^(F+1) */
        if (t > 32767) t = 32767;
        if (t < -32767) t = -32767;
#else
        int16_t t = (int16_t)(lu[c] + h->vu[c]);     /* 16 bits on the AVR */
#endif
        m[c] = (int16_t)t;
        S += (uint32_t)FR_MUL16S(t, t);              /* < 2^(2F+2) (1 + 2^-F) */
    }
    e = (32u - fr_bits32(S)) >> 1;
    /* sin^2 2^15 = P 2^-k below; k < 1 only where |M|^2 < 2^-11 (L and V
     * within a degree of opposite: no half vector to speak of) */
    k = 43 - 2 * FK_F - 2 * (int)e;
    if (k < 1) return 0;
    y = fr_rsqrt_p15(fr_shl32(S, 2 * e));            /* 1/sqrt(S) = y 2^e / 2^31 */
    if (y > 65535u) y = 65535u;
    /* N x M in Q.2F, cut to Q.14: |N x M|^2 2^28 < 2^30.1 */
    sx = fk_cross_sq(h->n[1], m[2], h->n[2], m[1]) + fk_cross_sq(h->n[2], m[0], h->n[0], m[2]) +
         fk_cross_sq(h->n[0], m[1], h->n[1], m[0]);
    /* P = sx y^2 / 2^32 (a 32 x 16 product from two 16 x 16), and
     * sin^2 = sx 2^-28 / |M|^2 = sx 2^(2F - 90) y^2 2^(2e) = P 2^(2F + 2e - 58).
     * The sign of H.N is not kept: N.L > 0 here, and N.V >= 0 on any visible
     * hit, so H.N < 0 only by the rounding of N at a silhouette's terminator,
     * where |H.N| is a few 2^-F and its power nothing. */
    y = (FR_MUL16U(y, y) + 32768u) >> 16;
    P = FR_MUL16U(sx >> 16, y) + (FR_MUL16U(sx & 0xFFFFu, y) >> 16);
    P = (fr_shr32(P, (unsigned)k - 1u) + 1u) >> 1;            /* sin^2, Q.15 */
    return P >= 0x8000u ? 0 : FK_HALF_ONE - (fk_frac)P;       /* cos^2 */
}

/* x^(n/2) for the cosine squared x in Q.15 (0 < x <= 1), by squaring in Q.15
 * (16x16 products rounded to nearest: 2^-16 each, from a factor that the
 * exponent has not yet amplified), times sqrt(x) for odd n. Q.15, F-free: the
 * highlight's arithmetic adds under a level to what N, L, V's directions leave */
/* fx64's highlight cone (fr_num_fx64.h): this kernel has none (a macro:
 * the Uno's -fno-inline would keep a function's call) */
#define fk_hl_cone_zero(h, l) ((void)(h), (void)(l), false)

FR_ALWAYS_INLINE fk_frac fk_pow(fk_frac x, uint16_t n)
{
    uint32_t r = (uint32_t)1 << 15, ux = (uint32_t)x, half = (uint32_t)1 << 14;
    uint16_t m = n >> 1;
    /* x^(n/2) <= e^(-(n/2)(1 - x)) < 2^-16 where (n/2)(1 - x) > 11.1: nothing */
    if (FR_MUL16U(n, FK_HALF_ONE - x) > 727449u) return 0;       /* 22.2 2^15 */
    if (n & 1u) r = fr_sqrt_p15(ux << 15);
    while (m != 0) {
        if (m & 1u) r = fr_shr32(FR_MUL16U(r, ux) + half, 15);
        m >>= 1;
        if (m != 0) {
            ux = fr_shr32(FR_MUL16U(ux, ux) + half, 15);
            if (ux == 0) return 0;
        }
    }
    return (fk_frac)r;
}

/* 255*Cp in Q.8: each term k*colour (Q.8, < 2^17) times a Q.F factor (<= 2^14)
 * fits 32 bits unsigned, and the sum of at most 9 terms < 2^21 */
FR_INLINE void fk_acc_init(fk_acc *a, const fr_scene *s, const fr_sphere *sp,
                           const fk_prep *pp)
{
    int c;
    (void)pp;
    a->sd8 = ((uint32_t)s->shadow_sd + 128u) >> 8;
    a->ks = ((uint32_t)sp->ks * 255u + 128u) >> 8;
    for (c = 0; c < 3; c++) {
        a->acc[c] = ((uint32_t)sp->ka * sp->color[c] + 128u) >> 8;
        a->lit[c] = ((uint32_t)sp->kd * sp->color[c] + 128u) >> 8;
    }
}

/* k f for k < 2^17 (a coefficient times a colour, Q.8) and f < 2^16: one 16 x 16
 * product and k's top bit, not a 32 x 32 call on the AVR */
FR_ALWAYS_INLINE uint32_t fk_mul17(uint32_t k, uint32_t f)
{
    uint32_t r = FR_MUL16U(k & 0xFFFFu, f);
    return k >> 16 ? r + (f << 16) : r;
}

FR_INLINE void fk_acc_diffuse(fk_acc *a, bool lit, fk_frac fctr)
{
    int c;
    for (c = 0; c < 3; c++) {
        uint32_t k = lit ? a->lit[c] : (a->lit[c] * a->sd8 + 128u) >> 8;
        a->acc[c] += fr_shr32(fk_mul17(k, (uint32_t)fctr) + ((uint32_t)1 << (FK_F - 1)), FK_F);
    }
}

/* hf in Q.15 (fk_pow): ks (< 2^17) times hf (<= 2^15) fits 32 bits */
FR_INLINE void fk_acc_spec(fk_acc *a, fk_frac hf)
{
    uint32_t add = fr_shr32(a->ks * (uint32_t)hf + ((uint32_t)1 << 14), 15);
    int c;
    for (c = 0; c < 3; c++) a->acc[c] += add;
}

FR_INLINE void fk_acc_out(const fk_acc *a, uint8_t out[3])
{
    int c;
    for (c = 0; c < 3; c++) {
        uint32_t v = (a->acc[c] + 128u) >> 8;
        out[c] = (uint8_t)(v > 255 ? 255 : v);
    }
}

/* ---- shadow segments ------------------------------------------------------ */

FR_INLINE void fk_seg_from_hit(fk_seg *g, const fr_scene *s, const fk_frame *f,
                               const fk_hit *h, int l)
{
    int k;
    (void)s; (void)l;
    for (k = 0; k < 3; k++) { g->a[k] = h->p[k]; g->u[k] = h->lu[k]; }
    g->len = h->llen;
    g->have_u = 1;
    g->sc = f->sc;
    /* an identical sphere cannot shadow the outer surface (the segment leaves
     * both at t = 0); on an inner hit it can (its far side) */
    g->twin = (uint8_t)(h->inner ? FK_NOTWIN : h->pp->twin);
}

FR_INLINE void fk_seg_from_bg(fk_seg *g, const fr_scene *s, const fk_frame *f, int l,
                              uint16_t i, uint16_t j)
{
    g->sc = f->sc;
    g->far = s->lights[l];   /* the point and unit(d) only if a candidate is tested */
    g->i = i;
    g->j = j;
    g->have_u = 0;
    g->twin = FK_NOTWIN;
}

/* the sphere lies a world unit clear of both the plane and a light at height
 * lz: a plane point's segment then meets it only well inside (a sign decides) */
FR_ALWAYS_INLINE bool fk_clear_between(const fr_sphere *sp, int32_t lz)
{
    return sp->center[2] - sp->radius >= FK_CONE && sp->center[2] + sp->radius <= lz - FK_CONE;
}

/* v reduced by one shift so that the larger of its components and lo fits
 * 14 bits; returns the shift */
FR_INLINE unsigned fk_reduce14(int32_t v[3], uint32_t lo)
{
    unsigned b, sh;
    int k;
    for (k = 0; k < 3; k++)
        if ((uint32_t)fr_abs32(v[k]) > lo) lo = (uint32_t)fr_abs32(v[k]);
    b = fr_bits32(lo);
    sh = b > 14 ? b - 14 : 0;
    for (k = 0; k < 3; k++) v[k] = fr_rsr32_away(v[k], sh);
    return sh;
}

/* A root in (eps, |d| - eps) along the segment's unit direction u: with
 * m = a - C scaled (with R) to 14 bits, D = R^2 - |m x u|^2 and the roots are
 * -b +- sqrt(D), b = u.m.
 *
 * A plane point's segment and a sphere strictly between the plane and the
 * light (a world unit clear of both) need neither u nor a root: any point
 * where the line meets the sphere lies inside the segment, well clear of the
 * eps window, so it is blocked exactly when R^2 |d|^2 - |m x d|^2 >= 0
 * (Lagrange again). d = L - a is then reduced to 14 bits once per segment
 * (kept in u, |d|^2 in len: have_u = 2) and m and R are scaled as below, so
 * the resolution is the same, max(|m|, R) 2^-14. */
FR_INLINE bool fk_seg_hits(fk_seg *g, const fr_sphere *sp, const fk_prep *pp)
{
    int32_t m[3], w[3], rf, bb = 0, lenf, sq, s0, s1, lo, hi, lim;
    uint32_t w2;
    unsigned sh;
    int k;
    bool plane = false;
    if (g->have_u != 1) {
        int32_t d[3];
        if (!g->have_u) {
            g->a[0] = fk_coord(g->i);
            g->a[1] = fk_coord(g->j);
            g->a[2] = 0;
        }
        plane = fk_clear_between(sp, g->far[2]);
        if (!plane || !g->have_u) {
            for (k = 0; k < 3; k++) d[k] = g->far[k] - g->a[k];
            if (plane) {
                (void)fk_reduce14(d, 0);
                for (k = 0; k < 3; k++) g->u[k] = (int16_t)d[k];
                g->len = FR_MUL16S(g->u[0], g->u[0]) + FR_MUL16S(g->u[1], g->u[1]) +
                          FR_MUL16S(g->u[2], g->u[2]);          /* < 3 2^28 */
                g->have_u = 2;
            } else {
                g->len = fk_unit3(d, g->u);
                g->have_u = 1;
            }
        }
    }
    if (pp->twin == g->twin) return false;
    for (k = 0; k < 3; k++) m[k] = g->a[k] - sp->center[k];
    if (!plane) {
        /* coarse first, at the frame's segment scale (|m| >> sc fits 16 bits,
         * rounded half up through a bias, no sign test): a sphere clearly
         * behind the origin, beyond the far end or off the line is rejected,
         * the products compared unshifted with the bound times 2^F; the
         * margin of 3 units covers the rounding */
        unsigned sc = g->sc;
        const uint32_t bias = (uint32_t)1 << 30;       /* |m| < 2^28: m + bias > 0 */
        uint32_t hb = bias + (((uint32_t)1 << sc) >> 1), bs = fr_shr32(bias, sc);
        int32_t c0 = (int32_t)(fr_shr32((uint32_t)m[0] + hb, sc) - bs),
                c1 = (int32_t)(fr_shr32((uint32_t)m[1] + hb, sc) - bs),
                c2 = (int32_t)(fr_shr32((uint32_t)m[2] + hb, sc) - bs);
        int32_t rc = (int32_t)fr_shl32s((int32_t)fr_shr32((uint32_t)sp->radius, sc) + 3, FK_F), x;
        x = FR_MUL16S(c0, g->u[0]) + FR_MUL16S(c1, g->u[1]) + FR_MUL16S(c2, g->u[2]);
        if (x > rc || -x > (int32_t)fr_shl32(fr_shr32((uint32_t)g->len, sc), FK_F) + rc)
            return false;
        x = FR_MUL16S(c1, g->u[2]) - FR_MUL16S(c2, g->u[1]);
        if (x > rc || -x > rc) return false;
        x = FR_MUL16S(c2, g->u[0]) - FR_MUL16S(c0, g->u[2]);
        if (x > rc || -x > rc) return false;
        x = FR_MUL16S(c0, g->u[1]) - FR_MUL16S(c1, g->u[0]);
        if (x > rc || -x > rc) return false;
    }
    sh = fk_reduce14(m, (uint32_t)sp->radius);
    rf = fr_rsr32_away(sp->radius, sh);
    if (plane) {
        lim = 2 * rf + 1;                     /* |w| <= rf |d| 2^-14 < 2 rf on a hit */
    } else {
        bb = fr_rsr32_away(FR_MUL16S(m[0], g->u[0]) + FR_MUL16S(m[1], g->u[1]) + FR_MUL16S(m[2], g->u[2]),
                    FK_F);
        if (bb > rf + 1) return false;                  /* wholly behind the origin */
        lenf = (int32_t)fr_shr32((uint32_t)g->len, sh);
        if (-bb > lenf + rf + 1) return false;          /* wholly beyond the far end */
        lim = rf;
    }
    w[0] = FR_MUL16S(m[1], g->u[2]) - FR_MUL16S(m[2], g->u[1]);
    w[1] = FR_MUL16S(m[2], g->u[0]) - FR_MUL16S(m[0], g->u[2]);
    w[2] = FR_MUL16S(m[0], g->u[1]) - FR_MUL16S(m[1], g->u[0]);
    for (k = 0; k < 3; k++) w[k] = plane ? fr_rsr32_away(w[k], 14) : fr_rsr32_away(w[k], FK_F);
    w2 = 0;
    for (k = 0; k < 3; k++) {
        int32_t a = fr_abs32(w[k]);
        if (a > lim) return false;
        w2 += FR_MUL16U(a, a);                  /* < 2^32 */
    }
    if (plane)   /* rf^2 |d|^2 / 2^28 in two rounded 32-bit products (|d|^2 >= 2^26) */
        return w2 <= (uint32_t)rf * (((uint32_t)rf * fr_shr32((uint32_t)g->len + 2048u, 12) +
                                      32768u) >> 16);
    if (w2 > FR_MUL16U(rf, rf)) return false;
    sq = (int32_t)fr_sqrt_p15(FR_MUL16U(rf, rf) - w2);
    s0 = fr_shl32s(-bb - sq, sh);                          /* coordinates */
    s1 = fr_shl32s(-bb + sq, sh);
    lo = FK_EPS;
    hi = g->len - FK_EPS;
    return (s0 > lo && s0 < hi) || (s1 > lo && s1 < hi);
}


/* ---- plane shadows along a row, by runs (fr_render.c, FK_PLANE_RUNS) ----------
 * For a plane point X = (x, j, 0) and a sphere a world unit clear of both the
 * plane and the light, the segment is blocked exactly when the line XL meets
 * the sphere: g = R^2 |L - X|^2 - |(X - C) x (L - C)|^2 >= 0 (Lagrange). Per
 * row and footprint, X - C and R are reduced by one shift s1 (to 14 bits over
 * the footprint's pixels of the row) and L - X, L - C by one shift s2; with
 * both <= 12 a pixel is 2^(12 - s) reduced units exactly, so g is an integer
 * quadratic in x, evaluated exactly in two words. Where it is concave (its
 * x^2 coefficient negative) the pixels with g >= 0 are one run, found by
 * walking from the previous row's run with exact evaluations: each pixel of
 * the row then costs two compares. Elsewhere (convex, or s > 12) the row's
 * pixels keep the segment test, which decides these spheres by the same sign
 * with both vectors reduced per pixel. Either way the decision of a pixel is a
 * function of the scene, the light, the sphere and the pixel alone. */
#define FK_RUN_NONE INT16_MIN      /* no run: the segment test decides */

typedef struct {
    int32_t k1, k2;           /* a pixel in the two reductions */
    int32_t c1x, l2x;         /* C.x reduced by s1, L.x by s2 */
    int32_t my, mz, ex, ey, ez;
    uint32_t r2, dyz2;        /* R^2 and (L - X)'s y, z part squared, reduced */
    fr_w2 wx2;                /* the x component of (X - C) x (L - C), squared */
} fk_run;

/* g's two parts at pixel x: p = R^2 |L - X|^2 and w = |(X - C) x (L - C)|^2
 * (reduced; every factor < 2^15, so p < 2^61 and w < 3 2^58) */
FR_INLINE void fk_run_pw(const fk_run *sp, int32_t x, fr_w2 *p, fr_w2 *w)
{
    int32_t mx = x * sp->k1 - sp->c1x, dx = sp->l2x - x * sp->k2;
    int32_t wy = sp->mz * sp->ex - mx * sp->ez, wz = mx * sp->ey - sp->my * sp->ex;
    fr_umul32_w2(sp->r2, (uint32_t)(dx * dx) + sp->dyz2, &p->hi, &p->lo);
    *w = fr_w2_add(sp->wx2, fr_w2_add(fr_w2_sq(wy), fr_w2_sq(wz)));
}

/* g at a pixel as its two parts (fr_run.h compares them without forming g) */
typedef struct { fr_w2 p, w; } fk_run_val;

FR_ALWAYS_INLINE void fk_run_at(const fk_run *sp, int32_t x, fk_run_val *v) { fk_run_pw(sp, x, &v->p, &v->w); }

FR_ALWAYS_INLINE bool fk_run_nonneg(const fk_run_val *v) { return fr_w2_ge(v->p, v->w); }

/* g(x) > g(y), from their parts: p_x + w_y > p_y + w_x (sums < 2^64) */
FR_ALWAYS_INLINE bool fk_run_gt(const fk_run_val *x, const fk_run_val *y)
{
    return !fr_w2_ge(fr_w2_add(y->p, x->w), fr_w2_add(x->p, y->w));
}

#include "fr_run.h"

FR_ALWAYS_INLINE int32_t fk_max_abs3(int32_t m, int32_t a, int32_t b)
{
    return fr_max32(m, fr_max32(fr_abs32(a), fr_abs32(b)));
}

/* g of row j for light L and sphere sp over pixels [x0, x1] (x0 <= x1, both
 * on the image), reduced; false where a run does not decide (the sphere not
 * clear of the plane and the light, a reduction beyond 12 bits, g not concave) */
FR_INLINE bool fk_run_setup(const int32_t *L, const fr_sphere *sp, int32_t x0, int32_t x1,
                             int32_t j, fk_run *out)
{
    const int32_t *C = sp->center;
    int32_t X0 = fk_coord((uint16_t)x0), X1 = fk_coord((uint16_t)x1), Y = fk_coord((uint16_t)j);
    int32_t m1, m2, c1[3], r1, l2[3], dy;
    uint32_t e;
    unsigned s1, s2, b1, b2, u;
    fk_run sp2;
    if (!fk_clear_between(sp, L[2])) return false;
    m1 = fk_max_abs3(fk_max_abs3(sp->radius, X0 - C[0], X1 - C[0]), Y - C[1], C[2]);
    m2 = fk_max_abs3(fk_max_abs3(L[2], L[0] - X0, L[0] - X1), L[1] - Y, L[0] - C[0]);
    m2 = fk_max_abs3(m2, L[1] - C[1], L[2] - C[2]);
    b1 = fr_bits32((uint32_t)m1);
    b2 = fr_bits32((uint32_t)m2);
    s1 = b1 > 14 ? b1 - 14 : 0;
    s2 = b2 > 14 ? b2 - 14 : 0;
    if (s1 > 12 || s2 > 12) return false;
    sp2.k1 = (int32_t)1 << (12 - s1);
    sp2.k2 = (int32_t)1 << (12 - s2);
    for (u = 0; u < 3; u++) {
        c1[u] = fr_rsr32_away(C[u], s1);
        l2[u] = fr_rsr32_away(L[u], s2);
    }
    r1 = fr_rsr32_away(sp->radius, s1);
    sp2.r2 = FR_MUL16U(r1, r1);
    sp2.c1x = c1[0];
    sp2.l2x = l2[0];
    sp2.my = j * sp2.k1 - c1[1];
    sp2.mz = -c1[2];
    sp2.ex = fr_rsr32_away(L[0] - C[0], s2);
    sp2.ey = fr_rsr32_away(L[1] - C[1], s2);
    sp2.ez = fr_rsr32_away(L[2] - C[2], s2);
    dy = l2[1] - j * sp2.k2;
    sp2.dyz2 = (uint32_t)(dy * dy) + (uint32_t)(l2[2] * l2[2]);
    sp2.wx2 = fr_w2_sq(sp2.my * sp2.ez - sp2.mz * sp2.ey);
    /* concave: k1^2 (ey^2 + ez^2) > R^2 k2^2, i.e. E 2^v > R^2 with v = 2 (s2 - s1)
     * (E < 2^31: each of ey, ez < 2^15) */
    e = (uint32_t)(sp2.ey * sp2.ey) + (uint32_t)(sp2.ez * sp2.ez);
    if (s2 >= s1 ? e <= fr_shr32(sp2.r2, 2u * (s2 - s1))
                 : (sp2.r2 > fr_shr32(0xffffffffu, 2u * (s1 - s2)) ||
                    e <= fr_shl32(sp2.r2, 2u * (s1 - s2)))) return false;
    *out = sp2;
    return true;
}


#endif
