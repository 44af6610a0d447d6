/* fr_num_fx32.h - the fx32 kernel: every per-pixel operation in 32-bit
 * registers (no 64-bit intermediates), for the Cortex-M0 and 8-bit parts.
 * F = FR_FX32_FRAC (8..14) is the build parameter (docs/numerics.md, "fx32").
 *
 * It cannot be exact, so visibility is decided from a normalised
 * discriminant: each sphere's viewer offset m, radius R and the rays d are
 * scaled by one power of two per sphere so that |m|, |d| < 1, and held in
 * Q.F. Written as D = |d|^2 R^2 - |m x d|^2 (Lagrange's identity), the test
 * avoids the cancellation of b^2 - a c: the cross product is exact in 32 bits
 * and small near the silhouette, so it is rescaled by a per-sphere shift
 * into 15 bits before squaring. The error is the rounding of m and d to F
 * bits at the sphere's scale. Hit points and light vectors are exact sums in
 * Q.12 world units (int32); unit vectors, N.L and H.N are Q.F. */
#ifndef FR_NUM_FX32_H
#define FR_NUM_FX32_H

#include "fr_scene.h"

#if FR_FX32_FRAC < 8 || FR_FX32_FRAC > 14
#error "FR_FX32_FRAC must be 8..14 (products of two Q.F values < 1 must fit 31 bits)"
#endif

#define FK_F FR_FX32_FRAC
#define FK_STR2(x) #x
#define FK_STR(x) FK_STR2(x)
#define FR_PROFILE_NAME "fx32-" FK_STR(FR_FX32_FRAC)
#define FK_ONE ((int32_t)1 << FK_F)
#define FK_CONE ((int32_t)FR_COORD_ONE)

typedef int32_t fk_key;       /* t in Q.15 */
typedef int32_t fk_frac;      /* Q.F */
typedef int32_t fk_unit[3];   /* Q.F */

typedef struct {
    unsigned e_ray;           /* the rays' components < 2^(e_ray-1), coordinate format */
} fk_frame;

typedef struct {
    int32_t m[3];             /* viewer - centre, Q.F at the sphere's scale */
    int32_t c;                /* |m|^2 - R^2, Q.2F */
    int32_t bound;            /* R * 2^F >= |m x d| on a hit, Q.2F */
    int32_t r2s;              /* R^2 shifted for the discriminant */
    uint8_t sh, s, s1;        /* scale shift (coordinates -> Q.F), cross and a shifts */
    int32_t mw[3];            /* viewer - centre, coordinate format */
} fk_prep;

typedef struct {
    int32_t wx, wy0, wz0;     /* the row's constant parts of m x d, Q.2F */
    int32_t byz, ayz;         /* ... of d.m and |d|^2 */
} fk_row;

typedef struct {
    int32_t d[3];             /* P1 - VP, coordinate format (exact) */
} fk_ray;

typedef struct {
    int32_t p[3], rel[3];     /* p and p - C, coordinate format */
    int32_t n[3], vu[3], lv[3];
    bool have_v;
    const fk_prep *pp;
} fk_hit;

typedef struct {
    int32_t a[3], d[3];       /* origin and direction, coordinate format */
    int32_t len_s;            /* |d| >> (e_d - 15) */
    unsigned e_d;
} fk_seg;

typedef struct {
    uint32_t acc[3], lit[3], dark[3], ks;   /* 255*Cp in Q.8 */
} fk_acc;

FR_INLINE int32_t fk_abs(int32_t x) { return x < 0 ? -x : x; }

/* number of bits of x >= 0 (0 for 0) */
FR_INLINE unsigned fk_bits(uint32_t x)
{
    unsigned n = 0;
    while (x) { x >>= 1; n++; }
    return n;
}

/* round-to-nearest x / 2^s for any sign, without shifting a negative value */
FR_INLINE int32_t fk_rsr(int32_t x, unsigned s)
{
    uint32_t u;
    if (s == 0) return x;
    if (x >= 0) return (int32_t)(((uint32_t)x + ((uint32_t)1 << (s - 1))) >> s);
    u = (uint32_t)0 - (uint32_t)x;
    return -(int32_t)((u + ((uint32_t)1 << (s - 1)) - 1u) >> s);
}

FR_INLINE uint32_t fk_isqrt32(uint32_t x)
{
    uint32_t res = 0, bit = (uint32_t)1 << 30;
    while (bit > x) bit >>= 2;
    while (bit != 0) {
        if (x >= res + bit) { x -= res + bit; res = (res >> 1) + bit; }
        else res >>= 1;
        bit >>= 2;
    }
    return res;
}

/* num / a in Q.15 for 0 <= num <= a: both scaled below 2^16 first */
FR_INLINE int32_t fk_frac15(uint32_t num, uint32_t a)
{
    while (a >= ((uint32_t)1 << 16)) { a >>= 1; num >>= 1; }
    if (a == 0) return 0;
    return (int32_t)((num << 15) / a);
}

/* Unit vector in Q.F of an int32 vector (|v_i| < 2^30): the largest component
 * is brought into [2^14, 2^15), so the sum of squares fits 32 bits. */
FR_INLINE void fk_unit3(const int32_t v[3], int32_t out[3])
{
    uint32_t m[3], top, len, inv;
    int i;
    for (i = 0; i < 3; i++) m[i] = (uint32_t)fk_abs(v[i]);
    top = m[0] > m[1] ? m[0] : m[1];
    if (m[2] > top) top = m[2];
    if (top == 0) { out[0] = out[1] = out[2] = 0; return; }
    while (top >= ((uint32_t)1 << 15)) { for (i = 0; i < 3; i++) m[i] >>= 1; top >>= 1; }
    while (top < ((uint32_t)1 << 14)) { for (i = 0; i < 3; i++) m[i] <<= 1; top <<= 1; }
    len = fk_isqrt32(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);   /* [2^14, 2^15.8) */
    inv = ((uint32_t)1 << 30) / len;                               /* (2^14.2, 2^16] */
    for (i = 0; i < 3; i++) {
        int32_t c = (int32_t)((m[i] * inv + ((uint32_t)1 << (29 - FK_F))) >> (30 - FK_F));
        if (c > FK_ONE) c = FK_ONE;
        out[i] = v[i] < 0 ? -c : c;
    }
}

FR_INLINE int32_t fk_dotf(const int32_t a[3], const int32_t b[3])
{
    return fk_rsr(a[0] * b[0] + a[1] * b[1] + a[2] * b[2], FK_F);
}

FR_INLINE int32_t fk_mulf(int32_t a, int32_t b) { return fk_rsr(a * b, FK_F); }

/* smallest e >= F with every |x| < 2^(e-1): the sphere's scale */
FR_INLINE unsigned fk_scale(uint32_t big)
{
    unsigned e = fk_bits(big) + 1;
    return e < FK_F ? FK_F : e;
}

FR_INLINE void fk_frame_init(const fr_scene *s, fk_frame *f)
{
    /* the rays' largest component over the image: at a corner */
    uint32_t big = (uint32_t)fk_abs(s->viewer[2]), v;
    v = (uint32_t)fk_abs(s->viewer[0]); if (v > big) big = v;
    v = (uint32_t)fk_abs((int32_t)(s->width - 1) * FK_CONE - s->viewer[0]); if (v > big) big = v;
    v = (uint32_t)fk_abs(s->viewer[1]); if (v > big) big = v;
    v = (uint32_t)fk_abs((int32_t)(s->height - 1) * FK_CONE - s->viewer[1]); if (v > big) big = v;
    f->e_ray = fk_bits(big) + 1;
}

FR_INLINE void fk_prep_sphere(const fr_scene *s, const fk_frame *f, const fr_sphere *sp,
                              fk_prep *p)
{
    uint32_t big = (uint32_t)sp->radius;
    unsigned e, bb;
    int32_t r;
    int k;
    for (k = 0; k < 3; k++) {
        p->mw[k] = s->viewer[k] - sp->center[k];
        if ((uint32_t)fk_abs(p->mw[k]) > big) big = (uint32_t)fk_abs(p->mw[k]);
    }
    e = fk_scale(big);
    if (f->e_ray > e) e = f->e_ray;
    p->sh = (uint8_t)(e - FK_F);
    for (k = 0; k < 3; k++) p->m[k] = fk_rsr(p->mw[k], p->sh);
    r = fk_rsr(sp->radius, p->sh);
    p->c = p->m[0] * p->m[0] + p->m[1] * p->m[1] + p->m[2] * p->m[2] - r * r;
    /* |m x d| <= |d| R < R * 2^F on a hit; s brings that bound below 2^14 */
    p->bound = r << FK_F;
    bb = fk_bits((uint32_t)p->bound);
    p->s = (uint8_t)(bb > 14 ? bb - 14 : 0);
    /* a R^2 >> 2s as (a >> s1) * (R^2 >> (2s - s1)), a < 2^2F */
    p->s1 = (uint8_t)(2 * FK_F > 15 ? 2 * FK_F - 15 : 0);
    if (p->s1 > 2 * p->s) p->s1 = (uint8_t)(2 * p->s);
    p->r2s = (int32_t)(((uint32_t)(r * r)) >> (2 * p->s - p->s1));
}

FR_INLINE void fk_ray_row(const fr_scene *s, uint16_t j, fk_ray *r)
{
    r->d[0] = -s->viewer[0];
    r->d[1] = (int32_t)j * FK_CONE - s->viewer[1];
    r->d[2] = -s->viewer[2];
}

FR_INLINE void fk_ray_next(fk_ray *r) { r->d[0] += FK_CONE; }

FR_INLINE void fk_row_start(const fk_prep *p, fk_row *st, const fk_ray *r)
{
    int32_t dy = fk_rsr(r->d[1], p->sh), dz = fk_rsr(r->d[2], p->sh);
    st->wx = p->m[1] * dz - p->m[2] * dy;
    st->wy0 = -(p->m[0] * dz);
    st->wz0 = p->m[0] * dy;
    st->byz = p->m[1] * dy + p->m[2] * dz;
    st->ayz = dy * dy + dz * dz;
}

FR_INLINE int fk_pixel(const fk_prep *p, fk_row *st, const fk_ray *r, fk_key *key)
{
    int32_t dx = fk_rsr(r->d[0], p->sh);
    int32_t wy = p->m[2] * dx + st->wy0, wz = st->wz0 - p->m[1] * dx;
    int32_t a, b, c, g1, num, sq, wsx, wsy, wsz;
    uint32_t lhs, rhs;
    int hit = 0;
    /* a component of m x d beyond R |d| already means a miss */
    if (fk_abs(st->wx) > p->bound || fk_abs(wy) > p->bound || fk_abs(wz) > p->bound) return 0;
    a = dx * dx + st->ayz;
    wsx = fk_rsr(st->wx, p->s); wsy = fk_rsr(wy, p->s); wsz = fk_rsr(wz, p->s);
    lhs = (uint32_t)(wsx * wsx) + (uint32_t)(wsy * wsy) + (uint32_t)(wsz * wsz);
    rhs = ((uint32_t)a >> p->s1) * (uint32_t)p->r2s;
    if (lhs > rhs) return 0;
    sq = (int32_t)(fk_isqrt32(rhs - lhs) << p->s);    /* sqrt(D), Q.2F */
    b = p->m[0] * dx + st->byz;
    c = p->c;
    g1 = a + 2 * b + c;
    if (c > 0 && b < 0 && (g1 <= 0 || a + b >= 0)) hit = 1;
    else if ((c < 0 || b < 0) && g1 >= 0 && a + b >= 0) hit = 2;
    if (!hit) return 0;
    num = hit == 1 ? -b - sq : -b + sq;
    if (num < 0) num = 0;
    if (num > a) num = a;
    *key = fk_frac15((uint32_t)num, (uint32_t)a);
    return hit;
}

/* t15 * v / 2^15 for |v| < 2^30, exactly rounded, in 32-bit products */
FR_INLINE int32_t fk_mul_t15(int32_t t15, int32_t v)
{
    int32_t hi = fk_rsr(v, 15) , lo = v - hi * 32768;   /* v = hi 2^15 + lo, |lo| <= 2^14 */
    return t15 * hi + fk_rsr(t15 * lo, 15);
}

FR_INLINE void fk_hit_at(const fr_scene *s, const fk_frame *f, const fk_prep *pp,
                         const fr_sphere *sp, bool inner, fk_key t15, const fk_ray *r,
                         fk_hit *h)
{
    int c;
    (void)s; (void)f;
    for (c = 0; c < 3; c++) {
        h->rel[c] = pp->mw[c] + fk_mul_t15(t15, r->d[c]);   /* p - C, exact sum */
        h->p[c] = sp->center[c] + h->rel[c];
    }
    fk_unit3(h->rel, h->n);
    if (inner) for (c = 0; c < 3; c++) h->n[c] = -h->n[c];
    h->have_v = false;
    h->pp = pp;
}

FR_INLINE void fk_hit_floor(const fk_hit *h, int64_t q[3])
{
    int k;
    for (k = 0; k < 3; k++) q[k] = h->p[k];
}

FR_INLINE fk_frac fk_light(const fr_scene *s, const fk_frame *f, fk_hit *h, int l,
                           fk_unit lu)
{
    int c;
    (void)f;
    for (c = 0; c < 3; c++) h->lv[c] = s->lights[l][c] - h->p[c];
    fk_unit3(h->lv, lu);
    return fk_dotf(h->n, lu);
}

FR_INLINE fk_frac fk_half(fk_hit *h, const fk_unit lu)
{
    int32_t hv[3], hu[3];
    int c;
    if (!h->have_v) {
        int32_t v[3];
        for (c = 0; c < 3; c++) v[c] = h->pp->mw[c] - h->rel[c];   /* VP - p */
        fk_unit3(v, h->vu);
        h->have_v = true;
    }
    for (c = 0; c < 3; c++) hv[c] = lu[c] + h->vu[c];
    fk_unit3(hv, hu);
    return fk_dotf(hu, h->n);
}

FR_INLINE fk_frac fk_pow(fk_frac x, uint16_t n)
{
    int32_t r = FK_ONE;
    while (n != 0) {
        if (n & 1u) r = fk_mulf(r, x);
        n >>= 1;
        if (n != 0) x = fk_mulf(x, x);
    }
    return r;
}

/* 255*Cp in Q.8: each term k*colour (Q.8, < 2^17) times a Q.F factor (<= 2^14)
 * fits 32 bits unsigned, and the sum of at most 9 terms < 2^21 */
FR_INLINE void fk_acc_init(fk_acc *a, const fr_scene *s, const fr_sphere *sp,
                           const fk_prep *pp)
{
    uint32_t sd8 = ((uint32_t)s->shadow_sd + 128u) >> 8;
    int c;
    (void)pp;
    a->ks = ((uint32_t)sp->ks * 255u + 128u) >> 8;
    for (c = 0; c < 3; c++) {
        a->acc[c] = ((uint32_t)sp->ka * sp->color[c] + 128u) >> 8;
        a->lit[c] = ((uint32_t)sp->kd * sp->color[c] + 128u) >> 8;
        a->dark[c] = (a->lit[c] * sd8 + 128u) >> 8;
    }
}

FR_INLINE void fk_acc_diffuse(fk_acc *a, bool lit, fk_frac fctr)
{
    int c;
    for (c = 0; c < 3; c++)
        a->acc[c] += ((lit ? a->lit[c] : a->dark[c]) * (uint32_t)fctr +
                      ((uint32_t)1 << (FK_F - 1))) >> FK_F;
}

FR_INLINE void fk_acc_spec(fk_acc *a, fk_frac hf)
{
    uint32_t add = (a->ks * (uint32_t)hf + ((uint32_t)1 << (FK_F - 1))) >> FK_F;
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

FR_INLINE void fk_seg_init(fk_seg *g, const int32_t a[3], const int32_t d[3])
{
    uint32_t big = 0;
    int32_t ds[3];
    unsigned sd;
    int k;
    for (k = 0; k < 3; k++) {
        g->a[k] = a[k];
        g->d[k] = d[k];
        if ((uint32_t)fk_abs(d[k]) > big) big = (uint32_t)fk_abs(d[k]);
    }
    g->e_d = fk_bits(big) + 1;
    sd = g->e_d > 15 ? g->e_d - 15 : 0;
    for (k = 0; k < 3; k++) ds[k] = fk_rsr(d[k], sd);
    g->len_s = (int32_t)fk_isqrt32((uint32_t)(ds[0] * ds[0] + ds[1] * ds[1] + ds[2] * ds[2]));
}

FR_INLINE void fk_seg_from_hit(fk_seg *g, const fr_scene *s, const fk_frame *f,
                               const fk_hit *h, int l)
{
    (void)s; (void)f; (void)l;
    fk_seg_init(g, h->p, h->lv);
}

FR_INLINE void fk_seg_from_bg(fk_seg *g, const fr_scene *s, const fk_frame *f, int l,
                              uint16_t i, uint16_t j)
{
    int32_t a[3], d[3];
    int k;
    (void)f;
    a[0] = (int32_t)i * FK_CONE;
    a[1] = (int32_t)j * FK_CONE;
    a[2] = 0;
    for (k = 0; k < 3; k++) d[k] = s->lights[l][k] - a[k];
    fk_seg_init(g, a, d);
}

/* A root t = u / |d|^2 in (eps/|d|, 1 - eps/|d|): the same normalised
 * discriminant as the primary rays, scaled per segment and sphere. */
FR_INLINE bool fk_seg_hits(const fk_seg *g, const fr_sphere *sp, const fk_prep *pp)
{
    int32_t m[3], d[3], w[3], r, b, c, dd, bound, sq, u0, u1, lo, hi;
    uint32_t big = (uint32_t)sp->radius, lhs = 0, rhs;
    unsigned e, sh, s, s1, bb, k, lsh;
    (void)pp;
    for (k = 0; k < 3; k++) {
        m[k] = g->a[k] - sp->center[k];
        if ((uint32_t)fk_abs(m[k]) > big) big = (uint32_t)fk_abs(m[k]);
        if ((uint32_t)fk_abs(g->d[k]) > big) big = (uint32_t)fk_abs(g->d[k]);
    }
    e = fk_scale(big);
    sh = e - FK_F;
    for (k = 0; k < 3; k++) { m[k] = fk_rsr(m[k], sh); d[k] = fk_rsr(g->d[k], sh); }
    r = fk_rsr(sp->radius, sh);
    b = d[0] * m[0] + d[1] * m[1] + d[2] * m[2];
    c = m[0] * m[0] + m[1] * m[1] + m[2] * m[2] - r * r;
    if (c > 0 && b >= 0) return false;          /* both roots behind the origin */
    w[0] = m[1] * d[2] - m[2] * d[1];
    w[1] = m[2] * d[0] - m[0] * d[2];
    w[2] = m[0] * d[1] - m[1] * d[0];
    bound = r << FK_F;
    for (k = 0; k < 3; k++) if (fk_abs(w[k]) > bound) return false;
    dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    bb = fk_bits((uint32_t)bound);
    s = bb > 14 ? bb - 14 : 0;
    bb = fk_bits((uint32_t)dd);
    s1 = bb > 15 ? bb - 15 : 0;
    if (s1 > 2 * s) s1 = 2 * s;
    for (k = 0; k < 3; k++) { int32_t ws = fk_rsr(w[k], s); lhs += (uint32_t)(ws * ws); }
    rhs = ((uint32_t)dd >> s1) * (((uint32_t)(r * r)) >> (2 * s - s1));
    if (lhs > rhs) return false;
    sq = (int32_t)(fk_isqrt32(rhs - lhs) << s);
    /* lo = eps |d| in Q.2F: |d| = len_s 2^(e_d-15) / 2^sh (Q.F), eps = 2^4 / 2^sh */
    lsh = (g->e_d > 15 ? g->e_d - 15 : 0) + 4;
    lo = 2 * sh >= lsh ? fk_rsr(g->len_s, 2 * sh - lsh) : g->len_s << (lsh - 2 * sh);
    hi = dd - lo;
    u0 = -b - sq;
    u1 = -b + sq;
    return (u0 > lo && u0 < hi) || (u1 > lo && u1 < hi);
}

#endif
