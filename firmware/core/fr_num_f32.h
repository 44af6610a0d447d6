/* fr_num_f32.h - the f32 kernel: IEEE single precision, written the way a
 * careful float programmer would write the same semantics, as the baseline a
 * user would otherwise pick. It gets the same culling and specialisation as
 * fx64: the scene arrives in the fixed-point wire encoding and is converted
 * once per frame; visibility compares root numerators (no division per
 * sphere), the row-constant parts of a, b are hoisted, 1/R is precomputed.
 *
 * Soft-float on the Cortex-M0/M3 (libgcc's __aeabi_f*), hardware on a
 * Cortex-M4F. Every constant is a float literal: a stray double would link
 * double routines (the build uses -Wdouble-promotion). */
#ifndef FR_NUM_F32_H
#define FR_NUM_F32_H

#include "fr_scene.h"

#define FR_PROFILE_NAME "f32"
/* capabilities (fr_num.h): none; plane pixels test their segments */
#define FK_NO_LIGHT_BOX 0
#define FK_PLANE_RUNS 0
#define FK_FLAT_CLASS 0
#define FK_HIT_FAR 0
#define FK_ONE 1.0f

typedef float fk_key;      /* root numerator: t = key / a */
typedef float fk_frac;
typedef float fk_unit[3];

typedef struct {
    float lights[FR_MAX_LIGHTS][3];
    float viewer[3];
} fk_frame;

typedef struct {
    float m[3];            /* viewer - centre */
    float c;               /* |m|^2 - R^2 */
    float center[3], r2, inv_r;
    float ka, kd, kd_dark, ks;
} fk_prep;

typedef struct {
    float byz;             /* dy*my + dz*mz: the row's constant part of b */
} fk_row;

typedef struct {
    float d[3];
    float ayz;             /* dy^2 + dz^2 */
    float a;
} fk_ray;

typedef struct {
    float p[3], rel[3], n[3], vu[3], lv[3];
    bool have_v;
    const fk_prep *pp;
} fk_hit;

typedef struct {
    float a[3], d[3], dd, lo;    /* origin, direction, |d|^2, eps*|d| */
} fk_seg;

typedef struct {
    float acc[3], lit[3], dark[3], ks;   /* 255*Cp */
} fk_acc;

/* sqrt: the FPU's instruction where there is one (x86, Cortex-M4F built with
 * -fno-math-errno); otherwise (Cortex-M without FPU, RV32 without F) the
 * classic bit-by-bit square root of the significand (as newlib's sqrtf),
 * correctly rounded. x >= 0 here. */
#if defined(__NO_MATH_ERRNO__) && \
    !(defined(__arm__) && !(defined(__ARM_FP) && (__ARM_FP & 4))) && \
    !(defined(__riscv) && !defined(__riscv_flen))
FR_INLINE float fk_sqrtf(float x) { return __builtin_sqrtf(x); }
#else
FR_INLINE float fk_sqrtf(float x)
{
    uint32_t ix, q = 0, s = 0, r = 0x01000000u, t;
    int32_t m;
    float out;
    memcpy(&ix, &x, 4);
    if (ix == 0 || ix >= 0x7f800000u) return x;   /* 0, inf, nan (never negative here) */
    m = (int32_t)(ix >> 23);
    if (m == 0) {                                  /* subnormal: normalise */
        while ((ix & 0x00800000u) == 0) { ix <<= 1; m--; }
        m++;
    }
    m -= 127;
    ix = (ix & 0x007fffffu) | 0x00800000u;
    if ((uint32_t)m & 1u) ix += ix;            /* odd exponent: double x */
    m = m >= 0 ? m / 2 : -((-m + 1) / 2);
    ix += ix;
    while (r != 0) {
        t = s + r;
        if (t <= ix) { s = t + r; ix -= t; q += r; }
        ix += ix;
        r >>= 1;
    }
    if (ix != 0) q += q & 1u;                      /* round to nearest even */
    ix = (q >> 1) + 0x3f000000u + ((uint32_t)m << 23);
    memcpy(&out, &ix, 4);
    return out;
}
#endif

#define FK_COORD_SCALE (1.0f / (float)FR_COORD_ONE)
#define FK_COEF_SCALE (1.0f / (float)FR_COEF_ONE)

FR_INLINE float fk_dot(const float a[3], const float b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

FR_INLINE void fk_unit3(const float v[3], float out[3])
{
    float l2 = fk_dot(v, v), inv;
    int k;
    if (l2 <= 0.0f) { out[0] = out[1] = out[2] = 0.0f; return; }
    inv = 1.0f / fk_sqrtf(l2);
    for (k = 0; k < 3; k++) out[k] = v[k] * inv;
}

FR_INLINE void fk_frame_init(const fr_scene *s, fk_frame *f)
{
    int l, k;
    for (l = 0; l < s->nlights; l++)
        for (k = 0; k < 3; k++) f->lights[l][k] = (float)s->lights[l][k] * FK_COORD_SCALE;
    for (k = 0; k < 3; k++) f->viewer[k] = (float)s->viewer[k] * FK_COORD_SCALE;
}

FR_INLINE void fk_prep_sphere(const fr_scene *s, const fk_frame *f, const fr_sphere *sp,
                              fk_prep *p)
{
    (void)f;
    float r = (float)sp->radius * FK_COORD_SCALE;
    int k;
    for (k = 0; k < 3; k++) {
        p->center[k] = (float)sp->center[k] * FK_COORD_SCALE;
        p->m[k] = (float)s->viewer[k] * FK_COORD_SCALE - p->center[k];
    }
    p->r2 = r * r;
    p->inv_r = 1.0f / r;
    p->c = fk_dot(p->m, p->m) - p->r2;
    p->ka = (float)sp->ka * FK_COEF_SCALE;
    p->kd = (float)sp->kd * FK_COEF_SCALE;
    p->kd_dark = p->kd * ((float)s->shadow_sd * FK_COEF_SCALE);
    p->ks = (float)sp->ks * FK_COEF_SCALE;
}

FR_INLINE void fk_ray_row(const fr_scene *s, const fk_frame *f, uint16_t j, fk_ray *r)
{
    (void)f;
    float vx = (float)s->viewer[0] * FK_COORD_SCALE;
    r->d[0] = -vx;
    r->d[1] = (float)j - (float)s->viewer[1] * FK_COORD_SCALE;
    r->d[2] = -(float)s->viewer[2] * FK_COORD_SCALE;
    r->ayz = r->d[1] * r->d[1] + r->d[2] * r->d[2];
    r->a = r->d[0] * r->d[0] + r->ayz;
}

FR_INLINE void fk_ray_next(fk_ray *r)
{
    r->d[0] += 1.0f;
    r->a = r->d[0] * r->d[0] + r->ayz;
}

FR_INLINE void fk_row_start(const fk_prep *p, fk_row *st, const fk_ray *r)
{
    st->byz = r->d[1] * p->m[1] + r->d[2] * p->m[2];
}

/* Roots of a t^2 + 2 b t + c: t = (-b -+ sqrt(D)) / a, D = b^2 - a c. The hit
 * is the outer root if in (0, 1], else the inner one; compared as numerators
 * in (0, a], since a is the same for every sphere on the ray. The roots
 * classify the hit (FK_FLAT_CLASS 0: a flat pixel takes them too). */
FR_INLINE int fk_pixel(const fk_prep *p, fk_row *st, const fk_ray *r, fk_key *key)
{
    float b = r->d[0] * p->m[0] + st->byz;
    float disc = b * b - r->a * p->c, sq, num;
    if (disc < 0.0f) return 0;
    sq = fk_sqrtf(disc);
    num = -b - sq;
    if (num > 0.0f && num <= r->a) { *key = num; return 1; }
    num = -b + sq;
    if (num > 0.0f && num <= r->a) { *key = num; return 2; }
    return 0;
}

FR_INLINE void fk_hit_at(const fr_scene *s, const fk_frame *f, const fk_prep *pp,
                         const fr_sphere *sp, const fk_row *st, bool inner, fk_key num,
                         const fk_ray *r, fk_hit *h)
{
    float t = num / r->a;
    int c;
    (void)s; (void)sp; (void)st;
    for (c = 0; c < 3; c++) {
        h->rel[c] = pp->m[c] + t * r->d[c];            /* p - C */
        h->p[c] = f->viewer[c] + t * r->d[c];
        h->n[c] = h->rel[c] * pp->inv_r;
        if (inner) h->n[c] = -h->n[c];
    }
    h->have_v = false;
    h->pp = pp;
}

/* floor of p's height in coordinate format, for the shadow footprint test (which
 * allows one coordinate unit either way, far more than float's error). Via
 * int32 (a hit point is within 2^16 units, so 2^28 coordinate units): libgcc's
 * float <-> int64 conversions would link double routines. */
FR_INLINE int32_t fk_hit_floor_z(const fk_hit *h)
{
    float x = h->p[2] * (float)FR_COORD_ONE;
    int32_t v = (int32_t)x;
    if ((float)v > x) v--;
    return v;
}

FR_INLINE fk_frac fk_light(const fr_scene *s, const fk_frame *f, fk_hit *h, int l,
                           fk_unit lu)
{
    int c;
    (void)s;
    for (c = 0; c < 3; c++) h->lv[c] = f->lights[l][c] - h->p[c];
    fk_unit3(h->lv, lu);
    return fk_dot(h->n, lu);
}

FR_INLINE fk_frac fk_half(fk_hit *h, const fk_unit lu)
{
    float hv[3], hu[3];
    int c;
    if (!h->have_v) {
        float v[3];
        for (c = 0; c < 3; c++) v[c] = h->pp->m[c] - h->rel[c];   /* VP - p */
        fk_unit3(v, h->vu);
        h->have_v = true;
    }
    for (c = 0; c < 3; c++) hv[c] = lu[c] + h->vu[c];
    fk_unit3(hv, hu);
    return fk_dot(hu, h->n);
}

/* x^n by squaring: there is no powf in a freestanding core */
/* fx64's highlight cone (fr_num_fx64.h): this kernel has none (a macro:
 * the Uno's -fno-inline would keep a function's call) */
#define fk_hl_cone_zero(h, l) ((void)(h), (void)(l), false)

FR_INLINE fk_frac fk_pow(fk_frac x, uint16_t n)
{
    float r = 1.0f;
    while (n != 0) {
        if (n & 1u) r *= x;
        n >>= 1;
        if (n != 0) x *= x;
    }
    return r;
}

FR_INLINE void fk_acc_init(fk_acc *a, const fr_scene *s, const fr_sphere *sp,
                           const fk_prep *pp)
{
    int c;
    (void)s;
    a->ks = pp->ks * 255.0f;
    for (c = 0; c < 3; c++) {
        float col = (float)sp->color[c];
        a->acc[c] = pp->ka * col;
        a->lit[c] = pp->kd * col;
        a->dark[c] = pp->kd_dark * col;
    }
}

FR_INLINE void fk_acc_diffuse(fk_acc *a, bool lit, fk_frac fctr)
{
    int c;
    for (c = 0; c < 3; c++) a->acc[c] += (lit ? a->lit[c] : a->dark[c]) * fctr;
}

FR_INLINE void fk_acc_spec(fk_acc *a, fk_frac hf)
{
    int c;
    for (c = 0; c < 3; c++) a->acc[c] += a->ks * hf;
}

FR_INLINE void fk_acc_out(const fk_acc *a, uint8_t out[3])
{
    int c;
    for (c = 0; c < 3; c++) {
        float v = a->acc[c] + 0.5f;         /* >= 0.5: truncation is floor */
        out[c] = v >= 255.0f ? 255 : (uint8_t)v;
    }
}

FR_INLINE void fk_seg_init(fk_seg *g, const float a[3], const float d[3])
{
    int k;
    for (k = 0; k < 3; k++) { g->a[k] = a[k]; g->d[k] = d[k]; }
    g->dd = fk_dot(d, d);
    g->lo = fk_sqrtf(g->dd) * (1.0f / 256.0f);    /* eps * |d|, eps = 1/256 */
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
    float a[3], d[3];
    int k;
    (void)s;
    a[0] = (float)i;
    a[1] = (float)j;
    a[2] = 0.0f;
    for (k = 0; k < 3; k++) d[k] = f->lights[l][k] - a[k];
    fk_seg_init(g, a, d);
}

/* a root t = u / |d|^2 in (eps/|d|, 1 - eps/|d|), i.e. u in (lo, dd - lo) */
FR_INLINE bool fk_seg_hits(fk_seg *g, const fr_sphere *sp, const fk_prep *pp)
{
    float m[3], b, c, disc, sq, u0, u1, hi;
    int k;
    (void)sp;
    for (k = 0; k < 3; k++) m[k] = g->a[k] - pp->center[k];
    b = fk_dot(g->d, m);
    c = fk_dot(m, m) - pp->r2;
    if (c > 0.0f && b >= 0.0f) return false;     /* both roots behind the origin */
    disc = b * b - g->dd * c;
    if (disc < 0.0f) return false;
    sq = fk_sqrtf(disc);
    hi = g->dd - g->lo;
    u0 = -b - sq;
    u1 = -b + sq;
    return (u0 > g->lo && u0 < hi) || (u1 > g->lo && u1 < hi);
}

#endif
