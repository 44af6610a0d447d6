/* fr_num_fx64.h - the fx64 kernel (the default profile): wide fixed-point
 * words, 64-bit products and an exact 128-bit discriminant, so visibility is
 * decided exactly on the scene's Q.12 values (docs/numerics.md). It
 * implements the contract of fr_num.h in fr_fixed.h's arithmetic. */
#ifndef FR_NUM_FX64_H
#define FR_NUM_FX64_H

#include "fr_scene.h"

#define FR_PROFILE_NAME "fx64"
/* capabilities (fr_num.h): sphere hits cull their shadow candidates by the
 * footprint box; plane shadows by runs (below) */
#define FK_NO_LIGHT_BOX 0
#define FK_PLANE_RUNS 1
#define FK_FLAT_CLASS 1
#define FK_ONE ((int64_t)FR_UNIT_ONE)      /* 1.0 in fk_frac */

#define FK_ONE_Q16 ((int64_t)1 << 16)

/* fk_half skips the highlight where a 16-bit estimate of H.N proves its power
 * rounds to 0 (below); not on the AVR, where the 4 bytes a sphere cost RAM */
#ifndef FK_HL_SKIP
#if defined(__AVR__)
#define FK_HL_SKIP 0
#else
#define FK_HL_SKIP 1
#endif
#endif
/* a hit's segment test rejects a sphere wholly farther from light 0 than the
 * segment's origin by one product (fk_prep's near); not on the AVR, where the
 * bytes of its flash and of the segment on the deepest stack path are spent,
 * nor with FR_NO_CULLING (sim:nocull, which the images are compared with) */
#ifndef FK_NEAR_CULL
#if defined(__AVR__) || defined(FR_NO_CULLING)
#define FK_NEAR_CULL 0
#else
#define FK_NEAR_CULL 1
#endif
#endif
/* capability (fr_num.h): a hit's segment meets the far-sphere cull first */
#define FK_HIT_FAR FK_NEAR_CULL
/* one world unit squared, in the units of products of two coordinates */
#define FK_ONE_SQ ((int64_t)FR_COORD_ONE * FR_COORD_ONE)
/* coordinate -> Q.16 (hit points) */
#define FK_TO_Q16 (16 - FR_COORD_FRAC)

typedef int64_t fk_key;                  /* root numerator: t = key / a */
typedef int64_t fk_frac;                 /* N.L, H.N: Q.30 */
typedef int32_t fk_unit[3];              /* unit vector, Q.30 */

#if FK_HIT_FAR
typedef struct {
    uint32_t clear;      /* bit k: no other sphere can shadow a lit outer point of k from light 0 */
} fk_frame;
#else
typedef struct { int unused; } fk_frame;
#endif

typedef struct {
    int32_t m[3];        /* viewer - centre, coordinate format */
    uint32_t inv_r;      /* fr_recip_q30 of the Q.16 radius shifted to [2^31, 2^32), 0 if R = 0 */
    int64_t c;           /* |m|^2 - R^2: its sign says viewer outside */
    /* the constant second difference of the discriminant over 2^25 (it is a
     * multiple): 8 bytes where the 128-bit value took 16, which pay for the two
     * below (the micro:bit's RAM is budgeted to the word) */
    int64_t d2e;
#if FK_NEAR_CULL
    uint32_t near;       /* <= |C - light 0| - R - margin, Q.12 (0: none; fk_hit_far) */
#endif
#if FK_HL_SKIP
    uint16_t hl_zero;    /* largest H.N whose n-th power rounds to 0, >> 15 (Q.15); 0: no skip */
    uint8_t hl_nl;       /* Q.8: light 0's highlight is 0 where N.L <= this (fk_hl_cone; 0: none) */
    /* 32 - clz of the Q.16 radius, fk_normal's shift, in bits 0-5; bit 7 is
     * the hl_on hint (this sphere's last highlight was not 0: fk_half skips
     * the zero test), kept here as fk_prep has no byte to spare on the micro:bit */
    uint8_t inv_sh;
#define FK_INV_SH(p) ((unsigned)(p)->inv_sh & 63u)
#define FK_HL_ON(p) ((p)->inv_sh >= 128u)
#define FK_SET_HL_ON(p, on) ((p)->inv_sh = (uint8_t)(((p)->inv_sh & 63u) | ((on) ? 128u : 0u)))
#else
    uint8_t inv_sh;      /* 32 - clz of the Q.16 radius: fk_normal's shift */
#define FK_INV_SH(p) ((unsigned)(p)->inv_sh)
#endif
} fk_prep;

typedef struct {
    fr_i128 disc;        /* discriminant at the current pixel, exact */
    fr_i128 ddisc;       /* its first forward difference */
    int64_t bh;          /* d.m at the current pixel, exact */
} fk_row;

#if FR_FLAT_NO_ROOT
typedef struct {         /* what a flat pixel's root needs later */
    fr_i128 disc;
    int64_t bh;
} fk_back;
#endif

#if FK_HIT_FAR
/* fk_seg_misses's part that depends on the sphere and the light alone, kept
 * for the last pair a row's hits tested (a row's hits mostly test the same) */
typedef struct {
    const fr_sphere *sp;    /* the pair, NULL before the row's first */
    const int32_t *light;
    uint32_t top9;          /* top(C - L) >> 9 */
    int16_t u[3];           /* C - L cut by k */
    uint8_t k;
} fk_mcache;
#endif

typedef struct {
    int64_t d[3];        /* P1 - VP, coordinate format */
    int64_t a;           /* |d|^2 */
    int64_t da;          /* a's step to the next pixel: a is quadratic in x */
#if FK_HIT_FAR
    fk_mcache mc;        /* (the row's, on its stack: the micro:bit's RAM is full) */
#endif
} fk_ray;

typedef struct {
    int64_t p[3];           /* the hit point, Q.16 */
    int32_t n[3];           /* normal, Q.30 */
    int32_t vu[3];          /* unit(VP - p) = -d / |d|, once a highlight needs it */
    int32_t nv;             /* N.V, with vu */
    uint32_t ya;            /* fr_rsqrt32 of a's top word at the even shift ea (fk_hit_at) */
    uint8_t ea;
    bool have_v;
    int64_t t30;            /* t in Q.30 (for the probe) */
    int64_t lv[3];          /* light - p, Q.16, of the last fk_light */
    fr_dir ld;              /* ... its direction */
    int32_t nl;             /* ... and N.L, unclamped */
    const fk_ray *ray;
    fk_prep *pp;            /* writable for its hl_on hint alone */
} fk_hit;

/* Kept small: on the Uno a hit's segment is on the deepest stack path. */
typedef struct {
    const int64_t *a;       /* origin, Q.16: a hit's point (fk_hit's p, not copied), or ... */
    uint16_t ai, aj;        /* ... NULL for plane pixel (ai, aj): fk_seg_a */
    int64_t d[3], dd;       /* direction (Q.16; Q.(16-sd) once ready), |d|^2 */
    int32_t len8;           /* |d| < 2^29 (-1 until a test needs it) */
    unsigned sd;
    /* for fk_seg_misses: the light, d cut to 14 bits, |v|^2 (0: no filter),
     * and the part of the error margin that depends on the segment alone */
    const int32_t *light;
    const int32_t *w30;     /* d cut to 30 bits by fr_dir3 (a hit's L - p), or NULL */
    unsigned dbits;         /* with w30: the bits of d's largest magnitude (fr_dir.bits) */
    int16_t v[3];           /* |v| < 2^14 */
    uint32_t vv, slack;
    bool ready;             /* d, dd, v, vv and slack made (fk_seg_ready) */
#if FK_HIT_FAR
    fk_mcache *mc;          /* a hit's row's (fk_ray's; the hit's ray is otherwise const), or NULL */
#endif
} fk_seg;

/* Every term but the highlight is the sphere's colour times a scalar, so the
 * channels share one sum: out = colour * diff + spec, 255*Cp in Q.46 (the
 * same integers as three per-channel sums, one product per light fewer). */
typedef struct {
    int64_t diff, spec;      /* ka + sum of kd N.L (Q.46 / colour), sum of 255 ks hf */
    int32_t kd, kd_dark, ks;  /* kd_dark: on the AVR; elsewhere made by a shadowed light */
    const uint8_t *color;
#if !defined(__AVR__)
    uint32_t sd;
#endif
} fk_acc;

FR_INLINE bool fk_abs_below(int64_t x, int64_t lim) { return x < lim && -x < lim; }

/* |x| >> s, with x's sign: truncation toward zero, error < 1 */
#if defined(__AVR__)   /* the same, in assembly (fr_fixed.c): no frame, no static copy */
#define fk_cut(x, s) fr_avr_cut32((x), (s))
#else
FR_FAST_INLINE int32_t fk_cut(int32_t x, unsigned s)
{
    return x < 0 ? -(int32_t)fr_shr32(0u - (uint32_t)x, s) : (int32_t)fr_shr32((uint32_t)x, s);
}
#endif

/* x 2^4 (coordinate -> Q.16) for |x| 2^4 < 2^31: on the AVR four unrolled
 * shifts of the bit pattern, where avr-gcc loops a bit at a time */
#if defined(__AVR__) && FK_TO_Q16 == 4
FR_ALWAYS_INLINE uint32_t fk_q16_bits(uint32_t u)
{
    FR_AVR_SHL1(u);
    FR_AVR_SHL1(u);
    FR_AVR_SHL1(u);
    FR_AVR_SHL1(u);
    return u;
}
FR_ALWAYS_INLINE int32_t fk_q16(int32_t x)
{
    uint32_t u = fk_q16_bits((uint32_t)x);
    return u >> 31 ? -(int32_t)~u - 1 : (int32_t)u;   /* the pattern as int32 */
}
#define FK_Q16(x) fk_q16(x)
#define FK_Q16_BITS(u) fk_q16_bits(u)
#else
#define FK_Q16(x) ((x) * ((int32_t)1 << FK_TO_Q16))
#define FK_Q16_BITS(u) ((u) << FK_TO_Q16)
#endif

/* a.b for vectors whose components are known to fit 31 bits: 32x32
 * products (fr_smul32), which a Cortex-M0 does in a third of the time */
FR_INLINE int64_t fk_dot3s(const int64_t a[3], const int64_t b[3])
{
    return fr_smul32((int32_t)a[0], (int32_t)b[0]) + fr_smul32((int32_t)a[1], (int32_t)b[1]) +
           fr_smul32((int32_t)a[2], (int32_t)b[2]);
}

FR_INLINE int64_t fk_dot_q30(const int32_t a[3], const int32_t b[3])
{
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
    return fr_dot3_q30(a, b);   /* the same, in Thumb-1 (fr_fixed.c) */
#else
    int64_t s = fr_smul32(a[0], b[0]) + fr_smul32(a[1], b[1]) + fr_smul32(a[2], b[2]);
    return fr_rsr_up(s, FR_UNIT_FRAC);
#endif
}

/* b'^2 - a c, exactly: the discriminant of every quadratic the kernel solves
 * (in line on the AVR too: its call would add a frame to the deepest path) */
FR_ALWAYS_INLINE fr_i128 fk_disc(int64_t b, int64_t a, int64_t c)
{
    return fr_mul128_sub(b, b, a, c);
}

#if FK_HIT_FAR
FR_INLINE void fk_frame_init(const fr_scene *s, fk_frame *f) { (void)s; f->clear = 0; }
#else
FR_INLINE void fk_frame_init(const fr_scene *s, fk_frame *f) { (void)s; f->unused = 0; }
#endif

#if FK_HL_SKIP
/* An angle as its cosine and sine, Q.30 (fk_hl_cone's set-up). */
typedef struct { int32_t c, s; } fk_angle;

/* the angle of the vector (x, y), y >= 0, |x|, y < 2^62 */
FR_INLINE fk_angle fk_angle_of(int64_t x, int64_t y)
{
    int64_t v[3];
    int32_t u[3];
    fk_angle a;
    v[0] = x;
    v[1] = y;
    v[2] = 0;
    fr_unit3(v, u);
    a.c = u[0];
    a.s = u[1];
    return a;
}

FR_INLINE fk_angle fk_angle_sum(fk_angle a, fk_angle b)
{
    fk_angle r;
    r.c = fr_mul_q30(a.c, b.c) - fr_mul_q30(a.s, b.s);
    r.s = fr_mul_q30(a.s, b.c) + fr_mul_q30(a.c, b.s);
    return r;
}

/* The highlight cone, once a frame: the N.L (Q.8) at or below which light
 * 0's highlight on this sphere is 0, or 0 for none. H bisects L and V, so
 * the angle from N to H is at least angle(N, L) - angle(L, V) / 2; angle(L, V)
 * is at most the angle between the directions from the centre to the light
 * and to the viewer plus the sphere's angular radii as seen from each. A
 * pixel whose N.L says angle(N, L) >= acos(tau) + that half angle has
 * H.N <= tau, tau = z_n - 2^-8, and its power is 0: one comparison in place
 * of fk_half_is_zero's estimate. The derivation, its roundings
 * and its conditions (viewer and light outside the sphere, the hit point's
 * error small beside R) are in docs/numerics.md, "The highlight cone". */
FR_INLINE uint8_t fk_hl_cone(const fr_scene *s, const fr_sphere *sp, const fk_prep *p)
{
    int64_t a[3], b[3], ab = 0, t;
    uint64_t dl2 = 0, dmax2 = 0;
    fr_i128 xx;
    int32_t tau = ((int32_t)p->hl_zero << 15) - ((int32_t)1 << 22), sa;
    uint32_t dmax, rm = (uint32_t)sp->radius + 1u;   /* R + e_p, e_p < 1 coordinate unit */
    fk_angle g, half;
    int k, ci, cj;
    if (s->nlights == 0 || tau <= 0 || p->c <= 0) return 0;   /* viewer outside */
    /* the longest ray: the hit point's error e_p < 2^-14 + |d| 2^-28 world
     * units must be below a coordinate unit and R 2^-11 (docs/numerics.md) */
    for (ci = 0; ci < 2; ci++)
        for (cj = 0; cj < 2; cj++) {
            int64_t dx = (int64_t)(ci ? s->width - 1 : 0) * FR_COORD_ONE - s->viewer[0];
            int64_t dy = (int64_t)(cj ? s->height - 1 : 0) * FR_COORD_ONE - s->viewer[1];
            int64_t dz = -(int64_t)s->viewer[2];
            uint64_t d2 = (uint64_t)(dx * dx) + (uint64_t)(dy * dy) + (uint64_t)(dz * dz);
            if (d2 > dmax2) dmax2 = d2;
        }
    dmax = fr_isqrt64(dmax2) + 1u;
    if (dmax >= ((uint32_t)1 << 27) ||
        ((uint64_t)sp->radius << 17) < ((uint64_t)1 << 26) + dmax) return 0;
    for (k = 0; k < 3; k++) {
        a[k] = (int64_t)s->lights[0][k] - sp->center[k];   /* |.| < 2^28 */
        b[k] = (int64_t)s->viewer[k] - sp->center[k];
        ab += a[k] * b[k];
        dl2 += (uint64_t)(a[k] * a[k]);
    }
    if (dl2 <= (uint64_t)rm * rm) return 0;                /* light outside, by e_p */
    /* the angle between the centre's directions, from a.b and |a x b| */
    xx = fr_mul128(a[1] * b[2] - a[2] * b[1], a[1] * b[2] - a[2] * b[1]);
    xx = fr_i128_add(xx, fr_mul128(a[2] * b[0] - a[0] * b[2], a[2] * b[0] - a[0] * b[2]));
    xx = fr_i128_add(xx, fr_mul128(a[0] * b[1] - a[1] * b[0], a[0] * b[1] - a[1] * b[0]));
    g = fk_angle_of(ab, (int64_t)fr_isqrt128(xx));
    /* plus the angular radii: sin = R / D, cos = sqrt(D^2 - R^2) / D, the
     * root floored (a larger angle) */
    g = fk_angle_sum(g, fk_angle_of((int64_t)fr_isqrt64(dl2 - (uint64_t)rm * rm), rm));
    if (g.c < 0 || g.s < 0) return 0;                      /* past 90 degrees: none */
    g = fk_angle_sum(g, fk_angle_of((int64_t)fr_isqrt64((uint64_t)p->c), sp->radius));
    if (g.c < 0 || g.s < 0) return 0;
    half = fk_angle_of((int64_t)FR_UNIT_ONE + g.c, g.s);   /* its half */
    /* cos(acos(tau) + half), sin(acos(tau)) rounded up (a smaller bound) */
    sa = (int32_t)fr_isqrt64(((uint64_t)1 << 60) - (uint64_t)((int64_t)tau * tau)) + 1;
    t = (int64_t)fr_mul_q30(tau, half.c) - fr_mul_q30(sa, half.s);
    t -= ((int64_t)1 << 21) + ((int64_t)1 << 12);          /* |N| - 1 <= 2^-9, roundings 2^-18 */
    return t <= 0 ? 0 : (uint8_t)(t >> 22);
}
#endif

FR_INLINE void fk_prep_sphere(const fr_scene *s, const fk_frame *f, const fr_sphere *sp,
                              fk_prep *p)
{
    (void)f;
    int64_t mm = 0, mx2;
    int k;
    for (k = 0; k < 3; k++) {
        p->m[k] = s->viewer[k] - sp->center[k];
        mm += (int64_t)p->m[k] * p->m[k];
    }
    p->c = mm - (int64_t)sp->radius * sp->radius;
    /* 1/R for the normal (fk_hit_at): R < 2^27 is < 2^31 in Q.16 */
    {
        uint32_t r16 = (uint32_t)sp->radius << FK_TO_Q16;
        p->inv_r = r16 ? fr_recip_q30(r16 << FR_CLZ32(r16)) : 0u;
        p->inv_sh = (uint8_t)(r16 ? 32u - FR_CLZ32(r16) : 0u);
    }
    /* second difference of the discriminant along x: 2*one^2*(mx^2 - c) */
    mx2 = (int64_t)p->m[0] * p->m[0];
    p->d2e = mx2 - p->c;   /* R^2 - my^2 - mz^2, |.| < 2^56: d2 = d2e 2^25 (2 one^2) */
#if FK_HL_SKIP
    /* fr_pow_q30 is monotone in x (each step a rounded product of
     * non-negative factors), so its zeros are an interval [0, hl_zero]: found
     * by bisection, once a frame. Below n = 16 it is under 0.27, where the
     * estimate would cost more than it saves. */
    p->hl_zero = 0;
    p->hl_nl = 0;
    if (FR_FEATURE_HIGHLIGHTS && (s->effects & FR_FX_HIGHLIGHTS) && sp->ks != 0 && sp->n >= 16) {
        uint32_t lo = 0, hi = FR_UNIT_ONE;   /* pow(lo) = 0, pow(hi) = 1 */
        while (hi - lo > 1) {
            uint32_t mid = lo + (hi - lo) / 2;
            if (fr_pow_q30((int32_t)mid, sp->n) == 0) lo = mid;
            else hi = mid;
        }
        p->hl_zero = (uint16_t)(lo >> 15);   /* fk_half_is_zero compares Q.15 */
        p->hl_nl = fk_hl_cone(s, sp, p);
    }
#endif
#if FK_NEAR_CULL
    /* D = |C - L| of light 0 from its exact square (< 2^58), floored, less R
     * and a margin of a world unit plus D 2^-18 for fk_seg_hits's scaling
     * (docs/numerics.md, "The far-sphere cull") */
    p->near = 0;
    if (s->nlights > 0) {
        uint64_t dd = 0;
        uint32_t dl, cut;
        for (k = 0; k < 3; k++) {
            int32_t u = sp->center[k] - s->lights[0][k];
            uint32_t mu = u < 0 ? 0u - (uint32_t)u : (uint32_t)u;
            dd += fr_umul32(mu, mu);
        }
        dl = fr_isqrt64(dd);
        cut = (uint32_t)sp->radius + FR_COORD_ONE + (dl >> 18);
        p->near = dl > cut ? dl - cut : 0u;
    }
#endif
}

/* the ray of column 0 of row j */
FR_INLINE void fk_ray_row(const fr_scene *s, const fk_frame *f, uint16_t j, fk_ray *r)
{
    (void)f;
    int64_t ej;
    r->d[0] = -(int64_t)s->viewer[0];
    r->d[1] = (int64_t)j * FR_COORD_ONE - s->viewer[1];
    r->d[2] = -(int64_t)s->viewer[2];
    ej = r->d[1] * r->d[1] + r->d[2] * r->d[2];
    r->a = r->d[0] * r->d[0] + ej;
    r->da = 2 * FR_COORD_ONE * r->d[0] + FK_ONE_SQ;
#if FK_HIT_FAR
    r->mc.sp = NULL;
#endif
}

FR_INLINE void fk_ray_next(fk_ray *r)
{
    /* |d + (one, 0, 0)|^2 - |d|^2 = 2 one d.x + one^2, which grows by 2 one^2 */
#if defined(__AVR__) && FR_COORD_FRAC == 12
    /* the same sums on the bytes in memory, one carry chain each (LDD and STD
     * leave the carry alone), where avr-gcc's called __adddi3 under a full
     * register save. da's 2 one^2 =
     * 2^25 is 2 in byte 3, d.x's one = 2^12 is 0x10 in byte 1 (SUBI/SBCI of
     * the negation carry the complement of the borrow up). */
    uint8_t t;
    (void)sizeof(char[offsetof(fk_ray, a) == 24 && offsetof(fk_ray, da) == 32 ? 1 : -1]);
    __asm__ volatile(
        "ldd r18, Z+32\n\tldd r19, Z+33\n\tldd r20, Z+34\n\tldd r21, Z+35\n\t"
        "ldd r22, Z+36\n\tldd r23, Z+37\n\tldd r24, Z+38\n\tldd r25, Z+39\n\t"
        "ldd %0, Z+24\n\tadd %0, r18\n\tstd Z+24, %0\n\t"
        "ldd %0, Z+25\n\tadc %0, r19\n\tstd Z+25, %0\n\t"
        "ldd %0, Z+26\n\tadc %0, r20\n\tstd Z+26, %0\n\t"
        "ldd %0, Z+27\n\tadc %0, r21\n\tstd Z+27, %0\n\t"
        "ldd %0, Z+28\n\tadc %0, r22\n\tstd Z+28, %0\n\t"
        "ldd %0, Z+29\n\tadc %0, r23\n\tstd Z+29, %0\n\t"
        "ldd %0, Z+30\n\tadc %0, r24\n\tstd Z+30, %0\n\t"
        "ldd %0, Z+31\n\tadc %0, r25\n\tstd Z+31, %0\n\t"
        "subi r21, 0xfe\n\tsbci r22, 0xff\n\tsbci r23, 0xff\n\tsbci r24, 0xff\n\tsbci r25, 0xff\n\t"
        "std Z+35, r21\n\tstd Z+36, r22\n\tstd Z+37, r23\n\tstd Z+38, r24\n\tstd Z+39, r25\n\t"
        "ldd r19, Z+1\n\tldd r20, Z+2\n\tldd r21, Z+3\n\tldd r22, Z+4\n\t"
        "ldd r23, Z+5\n\tldd r24, Z+6\n\tldd r25, Z+7\n\t"
        "subi r19, 0xf0\n\tsbci r20, 0xff\n\tsbci r21, 0xff\n\tsbci r22, 0xff\n\t"
        "sbci r23, 0xff\n\tsbci r24, 0xff\n\tsbci r25, 0xff\n\t"
        "std Z+1, r19\n\tstd Z+2, r20\n\tstd Z+3, r21\n\tstd Z+4, r22\n\t"
        "std Z+5, r23\n\tstd Z+6, r24\n\tstd Z+7, r25"
        : "=&r"(t)
        : "z"(r)
        : "r18", "r19", "r20", "r21", "r22", "r23", "r24", "r25", "memory");
    (void)t;
#else
    r->a += r->da;
    r->da += 2 * FK_ONE_SQ;
    r->d[0] += FR_COORD_ONE;
#endif
}

/* Starts a sphere's exact row state at the pixel whose ray is r. */
FR_INLINE void fk_row_start(const fk_prep *p, fk_row *st, const fk_ray *r)
{
    int64_t step = (int64_t)p->m[0] * FR_COORD_ONE;    /* B = one * mx */
    int64_t bh = fr_smul32((int32_t)r->d[0], p->m[0]) + fr_smul32((int32_t)r->d[1], p->m[1]) +
                 fr_smul32((int32_t)r->d[2], p->m[2]);   /* |d| < 2^28 */
    /* D(i+1) - D(i) = 2B*bh + B^2 - c*(2*one*x + one^2) */
    fr_i128 dd = fr_i128_add(fr_mul128(2 * step, bh), fr_mul128(step, step));
    dd = fr_i128_sub(dd, fr_mul128(p->c, 2 * FR_COORD_ONE * r->d[0] + FK_ONE_SQ));
    st->bh = bh;
    st->disc = fk_disc(bh, r->a, p->c);
    st->ddisc = dd;
}

#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
/* disc += ddisc, then ddisc += d2e 2^25, as two ADDS/ADCS chains in Thumb-1
 * assembly, d2e 2^25's four words made in registers between them (shifts set
 * the carry, so not within a chain): two in-place 128-bit sums with d2
 * through the stack took a dozen instructions more. tests/c/thumb1_tests.c
 * compares the two. */
typedef char fk_row_layout[offsetof(fk_row, disc) == 0 && offsetof(fk_row, ddisc) == 16 ? 1 : -1];
FR_ALWAYS_INLINE void fk_row_step_asm(fk_row *st, int64_t d2e)
{
    uint64_t u = (uint64_t)d2e;
    uint32_t el = (uint32_t)u, eh = (uint32_t)(u >> 32), a, b, w3;
    __asm__ volatile(".syntax unified\n\t"
            "ldr %[a], [%[st], #0]\n\tldr %[b], [%[st], #16]\n\tadds %[a], %[a], %[b]\n\tstr %[a], [%[st], #0]\n\t"
            "ldr %[a], [%[st], #4]\n\tldr %[b], [%[st], #20]\n\tadcs %[a], %[a], %[b]\n\tstr %[a], [%[st], #4]\n\t"
            "ldr %[a], [%[st], #8]\n\tldr %[b], [%[st], #24]\n\tadcs %[a], %[a], %[b]\n\tstr %[a], [%[st], #8]\n\t"
            "ldr %[a], [%[st], #12]\n\tldr %[b], [%[st], #28]\n\tadcs %[a], %[a], %[b]\n\tstr %[a], [%[st], #12]\n\t"
            "lsrs %[b], %[el], #7\n\t"          /* word 1: (eh << 25) | (el >> 7) */
            "lsls %[el], %[el], #25\n\t"        /* word 0 */
            "lsls %[w3], %[eh], #25\n\t"
            "orrs %[b], %[w3]\n\t"
            "asrs %[eh], %[eh], #7\n\t"         /* word 2 */
            "asrs %[w3], %[eh], #24\n\t"        /* word 3: the sign */
            "ldr %[a], [%[st], #16]\n\tadds %[a], %[a], %[el]\n\tstr %[a], [%[st], #16]\n\t"
            "ldr %[a], [%[st], #20]\n\tadcs %[a], %[a], %[b]\n\tstr %[a], [%[st], #20]\n\t"
            "ldr %[a], [%[st], #24]\n\tadcs %[a], %[a], %[eh]\n\tstr %[a], [%[st], #24]\n\t"
            "ldr %[a], [%[st], #28]\n\tadcs %[a], %[a], %[w3]\n\tstr %[a], [%[st], #28]\n\t"
            ".syntax divided"
            : [a] "=&l"(a), [b] "=&l"(b), [w3] "=&l"(w3), [el] "+l"(el), [eh] "+l"(eh)
            : [st] "l"(st)
            : "cc", "memory");
}
#endif

/* Classifies the current pixel for one sphere (0 none, 1 outer, 2 inner; the
 * root numerator in *key where want) and steps the row state to the next
 * pixel. Out of line (below): in the row loop's body the row state's address
 * is rematerialised for every word of the 128-bit updates (Thumb-1 has 8 low
 * registers); there it stays in one. */
FR_ALWAYS_INLINE int fk_classify_step(const fk_prep *p, fk_row *st, const fk_ray *r,
                                      fk_key *key, bool want)
{
    int hit = 0;
    if (!fr_i128_neg_p(st->disc)) {
        int64_t bh = st->bh, c = p->c, a = r->a;
#if defined(__AVR__)
        int64_t g1 = a + 2 * bh + c;     /* g(1): pixel's power */
        bool before_end = a + bh >= 0;   /* vertex t* <= 1 */
        if (c > 0 && bh < 0 && (g1 <= 0 || before_end)) hit = 1;
        else if ((c < 0 || bh < 0) && g1 >= 0 && before_end) hit = 2;
#else
        /* the same decisions, g(1) = (a + bh) + bh + c formed only where
         * they read it (64-bit temporaries spill Thumb-1's registers) */
        int64_t ab = a + bh;
        bool before_end = ab >= 0;       /* vertex t* <= 1 */
        if (c > 0 && bh < 0) {
            if (before_end || ab + bh + c <= 0) hit = 1;
        } else if ((c < 0 || bh < 0) && before_end && ab + bh + c >= 0) {
            hit = 2;
        }
#endif
        if (hit && want) {
            int64_t sq = (int64_t)fr_isqrt128(st->disc);
            int64_t num = hit == 1 ? -bh - sq : -bh + sq;
            if (num < 0) num = 0;
            if (num > a) num = a;
            *key = num;
        }
    }
#if defined(__AVR__) && defined(__AVR_HAVE_MUL__)
    /* in place, and d2e 2^25 by fr_shl's and fr_asr's byte moves (fr_fixed.c),
     * where a product by 2^25 (fr_i128_mac) took its negations and byte rows */
    fr_i128_add_to(&st->disc, &st->ddisc);
#if FR_COORD_FRAC == 12
    {
        /* ddisc += d2e 2^25 and bh += m.x 2^12 on the bytes in memory: 2^25 is
         * d2e 2^1 from byte 3 up and 2^12 is m.x 2^4 from byte 1 up, then the
         * sign bytes (|d2e| < 2^56, so d2e 2^1 keeps its sign in bit 63), where
         * fr_shl, fr_asr, a 16-byte temporary, __ashldi3 and __adddi3 took four
         * times the cycles. The same integers. */
        uint64_t d2 = (uint64_t)p->d2e;
        uint32_t lo = (uint32_t)d2, hi = fr_hi32(d2), m0 = (uint32_t)p->m[0];
        uint8_t sg, t, ext;
        (void)sizeof(char[offsetof(fk_row, ddisc) == 16 && offsetof(fk_row, bh) == 32 ? 1 : -1]);
        __asm__ volatile(
            "lsl %A[lo]\n\trol %B[lo]\n\trol %C[lo]\n\trol %D[lo]\n\t"
            "rol %A[hi]\n\trol %B[hi]\n\trol %C[hi]\n\trol %D[hi]\n\t"
            "mov %[sg], %D[hi]\n\tlsl %[sg]\n\tsbc %[sg], %[sg]\n\t"
            "ldd %[t], Z+19\n\tadd %[t], %A[lo]\n\tstd Z+19, %[t]\n\t"
            "ldd %[t], Z+20\n\tadc %[t], %B[lo]\n\tstd Z+20, %[t]\n\t"
            "ldd %[t], Z+21\n\tadc %[t], %C[lo]\n\tstd Z+21, %[t]\n\t"
            "ldd %[t], Z+22\n\tadc %[t], %D[lo]\n\tstd Z+22, %[t]\n\t"
            "ldd %[t], Z+23\n\tadc %[t], %A[hi]\n\tstd Z+23, %[t]\n\t"
            "ldd %[t], Z+24\n\tadc %[t], %B[hi]\n\tstd Z+24, %[t]\n\t"
            "ldd %[t], Z+25\n\tadc %[t], %C[hi]\n\tstd Z+25, %[t]\n\t"
            "ldd %[t], Z+26\n\tadc %[t], %D[hi]\n\tstd Z+26, %[t]\n\t"
            "ldd %[t], Z+27\n\tadc %[t], %[sg]\n\tstd Z+27, %[t]\n\t"
            "ldd %[t], Z+28\n\tadc %[t], %[sg]\n\tstd Z+28, %[t]\n\t"
            "ldd %[t], Z+29\n\tadc %[t], %[sg]\n\tstd Z+29, %[t]\n\t"
            "ldd %[t], Z+30\n\tadc %[t], %[sg]\n\tstd Z+30, %[t]\n\t"
            "ldd %[t], Z+31\n\tadc %[t], %[sg]\n\tstd Z+31, %[t]\n\t"
            "mov %[sg], %D[m]\n\tlsl %[sg]\n\tsbc %[sg], %[sg]\n\tmov %[ext], %[sg]\n\t"
            "lsl %A[m]\n\trol %B[m]\n\trol %C[m]\n\trol %D[m]\n\trol %[ext]\n\t"
            "lsl %A[m]\n\trol %B[m]\n\trol %C[m]\n\trol %D[m]\n\trol %[ext]\n\t"
            "lsl %A[m]\n\trol %B[m]\n\trol %C[m]\n\trol %D[m]\n\trol %[ext]\n\t"
            "lsl %A[m]\n\trol %B[m]\n\trol %C[m]\n\trol %D[m]\n\trol %[ext]\n\t"
            "ldd %[t], Z+33\n\tadd %[t], %A[m]\n\tstd Z+33, %[t]\n\t"
            "ldd %[t], Z+34\n\tadc %[t], %B[m]\n\tstd Z+34, %[t]\n\t"
            "ldd %[t], Z+35\n\tadc %[t], %C[m]\n\tstd Z+35, %[t]\n\t"
            "ldd %[t], Z+36\n\tadc %[t], %D[m]\n\tstd Z+36, %[t]\n\t"
            "ldd %[t], Z+37\n\tadc %[t], %[ext]\n\tstd Z+37, %[t]\n\t"
            "ldd %[t], Z+38\n\tadc %[t], %[sg]\n\tstd Z+38, %[t]\n\t"
            "ldd %[t], Z+39\n\tadc %[t], %[sg]\n\tstd Z+39, %[t]"
            : [lo] "+r"(lo), [hi] "+r"(hi), [m] "+r"(m0), [sg] "=&r"(sg), [t] "=&r"(t),
              [ext] "=&r"(ext)
            : "z"(st)
            : "memory");
    }
#else
    {
        fr_i128 d2;
        d2.lo = (uint64_t)fr_shl(p->d2e, 2 * FR_COORD_FRAC + 1);   /* the bit pattern */
        d2.hi = (uint64_t)fr_asr(p->d2e, 63 - 2 * FR_COORD_FRAC);
        fr_i128_add_to(&st->ddisc, &d2);
    }
#endif
#elif defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
    fk_row_step_asm(st, p->d2e);
#else
    {
        fr_i128 d2;   /* d2e 2^25 in 128 bits: two constant shifts */
        d2.lo = (uint64_t)p->d2e << (2 * FR_COORD_FRAC + 1);
        d2.hi = (uint64_t)fr_asr(p->d2e, 63 - 2 * FR_COORD_FRAC);
        st->disc = fr_i128_add(st->disc, st->ddisc);
        st->ddisc = fr_i128_add(st->ddisc, d2);
    }
#endif
#if !(defined(__AVR__) && defined(__AVR_HAVE_MUL__) && FR_COORD_FRAC == 12)   /* (there: above) */
    st->bh += (int64_t)p->m[0] * FR_COORD_ONE;
#endif
    return hit;
}

FR_NOINLINE static int fk_pixel_step(const fk_prep *p, fk_row *st, const fk_ray *r, fk_key *key)
{
    return fk_classify_step(p, st, r, key, true);
}

FR_INLINE int fk_pixel(const fk_prep *p, fk_row *st, const fk_ray *r, fk_key *key)
{
    return fk_pixel_step(p, st, r, key);
}

#if FR_FLAT_NO_ROOT
/* the class alone: the exact discriminant decides it, no root needed */
FR_NOINLINE static int fk_pixel_class_step(const fk_prep *p, fk_row *st, const fk_ray *r,
                                           fk_back *b)
{
    if (b) {   /* by words: a struct copy is a memcpy call on the M0 */
        b->disc.lo = st->disc.lo;
        b->disc.hi = st->disc.hi;
        b->bh = st->bh;
    }
    return fk_classify_step(p, st, r, NULL, false);
}

FR_INLINE int fk_pixel_flat(const fk_prep *p, fk_row *st, const fk_ray *r, fk_back *b)
{
    return fk_pixel_class_step(p, st, r, b);
}

FR_NOINLINE static fk_key fk_root_back(const fk_back *b, const fk_ray *r, int hit)
{
    int64_t sq = (int64_t)fr_isqrt128(b->disc);
    int64_t num = hit == 1 ? -b->bh - sq : -b->bh + sq;
    if (num < 0) num = 0;
    if (num > r->a) num = r->a;
    return num;
}

FR_INLINE fk_key fk_key_back(const fk_back *b, const fk_prep *p, const fk_ray *r, int hit)
{
    (void)p;
    return fk_root_back(b, r, hit);
}
#endif

/* The normal (p - C) / R in Q.30: a product by 1/R, since |p - C| is R to
 * within the hit point's error (the bound of docs/numerics.md is the same as
 * normalising's); components clamped to 1.0. Normalised instead for R = 0. */
FR_INLINE void fk_normal(const fk_prep *pp, const fr_sphere *sp, const int32_t rel[3],
                         int32_t n[3])
{
    unsigned sh;
    int c;
    (void)sp;
    if (pp->inv_r == 0) {   /* R = 0: the offset is the hit point's error alone */
        int64_t r64[3];
        for (c = 0; c < 3; c++) r64[c] = rel[c];
        fr_unit3(r64, n);
        return;
    }
    /* rel / R16 = rel 2^e inv_r / 2^62, e = clz(R16) >= 1: Q.30 is >> (32 - e) */
    sh = FK_INV_SH(pp);
#if FR_THUMB1
    {
        /* fr_u64_rsr_up's words with its constants made once: 1 <= sh <= 31
         * (R16 < 2^31), so neither shift is by 32 */
        uint32_t half = (uint32_t)1 << (sh - 1u);
        unsigned ls = 32u - sh;
        FR_UNROLL3
        for (c = 0; c < 3; c++) {
            uint32_t m = rel[c] < 0 ? 0u - (uint32_t)rel[c] : (uint32_t)rel[c];
            uint64_t pr = fr_umul32(m, pp->inv_r);
            uint32_t lo = (uint32_t)pr, lo2 = lo + half, hi = (uint32_t)(pr >> 32) + (lo2 < lo ? 1u : 0u);
            uint32_t q = (hi << ls) | (lo2 >> sh);                  /* <= 2^30 (1 + 2^-20) */
            if (q > (uint32_t)FR_UNIT_ONE) q = FR_UNIT_ONE;
            n[c] = rel[c] < 0 ? -(int32_t)q : (int32_t)q;
        }
    }
#else
    for (c = 0; c < 3; c++) {
        uint32_t m = rel[c] < 0 ? 0u - (uint32_t)rel[c] : (uint32_t)rel[c];
        uint64_t q = fr_u64_rsr_up(fr_umul32(m, pp->inv_r), sh);   /* <= 2^30 (1 + 2^-20) */
        if (q > (uint64_t)FR_UNIT_ONE) q = FR_UNIT_ONE;
        n[c] = rel[c] < 0 ? -(int32_t)q : (int32_t)q;
    }
#endif
}

/* Hit point, offset from the centre and normal of the hit at t = num / a. */
FR_INLINE void fk_hit_at(const fr_scene *s, const fk_frame *f, const fk_prep *pp,
                         const fr_sphere *sp, const fk_row *st, bool inner, fk_key num,
                         const fk_ray *r, fk_hit *h)
{
    int32_t rel[3];         /* p - C, Q.16 */
    int c;
    (void)s; (void)f; (void)st;
    /* t = num / a in Q.30 (0 <= num <= a), by reciprocal, as fr_ratio_q30: no
     * 64-bit division. Its reciprocal's seed is the rsqrt of a's top word at
     * an even shift, kept for V = -d / |d| (fk_view_unit), so a highlight's
     * pixel takes one square root fewer; the Newton step squares the seed's
     * error either way (docs/numerics.md). */
    {
        unsigned e1 = fr_clz64((uint64_t)r->a), odd = e1 & 1u;   /* a > 0 on a hit */
        uint32_t d = fr_top32((uint64_t)r->a, e1);               /* [2^31, 2^32) */
        uint32_t n32 = fr_top32((uint64_t)num, e1);              /* <= d */
        uint32_t y = fr_rsqrt32(odd ? d >> 1 : d), z, w, t;      /* a's top word at e1 - odd */
        {
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
            uint64_t yy = fr_usq30_asm(y);   /* y <= 2^31: a square's three products */
#else
            uint64_t yy = fr_umul32(y, y);
#endif
#if defined(__AVR__)   /* a 64-bit shift by a constant is a library loop there */
            z = fr_top32(yy, 2u - odd);
#else                  /* constant shifts: a variable one is a call on the M0 */
            z = odd ? (uint32_t)(yy >> 31) : (uint32_t)(yy >> 30);   /* ~ 2^62 / d, (2^30, 2^31] */
#endif
        }
        w = fr_hi32(fr_umul32(d, z));
        z = fr_u64_bits(fr_umul32(z, ((uint32_t)1 << 31) - w), 30);   /* fr_recip_q30's step */
        t = fr_hi32(fr_umul32(n32, z));
        h->t30 = t > (uint32_t)FR_UNIT_ONE ? FR_UNIT_ONE : (int64_t)t;
        h->ya = y;
        h->ea = (uint8_t)(e1 - odd);
    }
    /* the hit point in Q.16: its offset from other spheres decides shadow
     * acne, so it keeps more bits than the scene's coordinates */
    FR_UNROLL3
    for (c = 0; c < 3; c++) {
        /* t d in Q.16, (t30 d + 2^25) >> 26 rounded as fr_rsr_up would, from the
         * unsigned product of |d| < 2^28: for d < 0 that is
         * -((t30 |d| + 2^25 - 1) >> 26), and below 2^32 either way */
        int32_t dc = (int32_t)r->d[c];
#if defined(__AVR__)
        /* fr_rsr_up itself, one copy in flash: fewer bytes than the words */
        uint32_t r32 = FK_Q16_BITS((uint32_t)pp->m[c]) +
                       (uint32_t)fr_rsr_up(fr_smul32((int32_t)h->t30, dc), 14 + FR_COORD_FRAC);
#else
        /* d's sign as a mask (all ones where d < 0): the magnitude, the
         * rounding's 2^25 - 1 and the signed t d without branches */
        uint32_t sg = 0u - (uint32_t)(dc < 0);
        uint32_t dm = ((uint32_t)dc ^ sg) - sg;
        uint64_t pr = fr_umul32((uint32_t)h->t30, dm);
        uint32_t lo = (uint32_t)pr, add = ((uint32_t)1 << 25) + sg, lo2 = lo + add;
        uint32_t q = (((uint32_t)(pr >> 32) + (lo2 < lo ? 1u : 0u)) << 6) | (lo2 >> 26);
        /* p - C = m + t d is within e_p of the sphere, |p - C| <= R + 2^-12 < 2^15
         * world units: it fits 31 bits in Q.16, so it is formed modulo 2^32,
         * whatever m and t d are on their own (docs/numerics.md) */
        uint32_t r32 = ((uint32_t)pp->m[c] << FK_TO_Q16) + ((q ^ sg) - sg);
#endif
        rel[c] = r32 >> 31 ? -(int32_t)~r32 - 1 : (int32_t)r32;
        /* |C| <= FR_COORD_MAX < 2^27: C in Q.16 is a 32-bit product */
#if FR_THUMB1
        h->p[c] = fr_add32_wide(FK_Q16(sp->center[c]), rel[c]);
#else
        h->p[c] = (int64_t)FK_Q16(sp->center[c]) + rel[c];
#endif
    }
    fk_normal(pp, sp, rel, h->n);
    if (inner) {
        FR_UNROLL3
        for (c = 0; c < 3; c++) h->n[c] = -h->n[c];
    }
    h->have_v = false;
    h->ray = r;
    /* the renderer's prep is not const: hl_on is the one field a pixel writes */
    h->pp = (fk_prep *)pp;
}

/* floor of the hit point's height in coordinates (|p| < 2^28 there) */
FR_INLINE int32_t fk_hit_floor_z(const fk_hit *h) { return (int32_t)fr_asr(h->p[2], FK_TO_Q16); }

/* N.L (unclamped) for light l; keeps L - p for the shadow segment */
FR_INLINE fk_frac fk_light(const fr_scene *s, const fk_frame *f, fk_hit *h, int l,
                           int32_t lu[3])
{
    int c;
    (void)f;
    (void)lu;   /* the direction is kept as its pieces (h->ld) instead */
    FR_UNROLL3
    for (c = 0; c < 3; c++)   /* (as the hit point: L in Q.16 fits 32 bits) */
#if FR_THUMB1
        h->lv[c] = fr_sub_wide(FK_Q16(s->lights[l][c]), h->p[c]);
#else
        h->lv[c] = (int64_t)FK_Q16(s->lights[l][c]) - h->p[c];
#endif
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
    h->nl = fr_dir3_dot(h->lv, &h->ld, h->n);   /* the same, in one call */
#else
    h->nl = fr_dir3(h->lv, &h->ld) ? fr_dir_dot(&h->ld, h->n) : 0;
#endif
    return h->nl;
}

/* V = -d / |d| from the ray (VP - p = -t d): a = |d|^2 exactly, and its
 * reciprocal square root is fk_hit_at's (a << ea in [2^62, 2^64)) */
FR_INLINE void fk_view_unit(const fk_hit *h, int32_t vu[3])
{
    const fk_ray *r = h->ray;
    unsigned ea = h->ea, sh;
    uint32_t y = h->ya;
    int c;
    sh = 32u - ea / 2;                       /* 1 / |d| = y 2^(ea/2 - 62) */
    FR_UNROLL3
    for (c = 0; c < 3; c++) {
        uint32_t m = FR_NEG64_AT(&r->d[c]) ? (uint32_t)-r->d[c] : (uint32_t)r->d[c];   /* < 2^28 */
        uint64_t q = fr_u64_rsr_up(fr_umul32(m, y), sh);   /* sh <= 29: a < 2^57 */
        if (q > (uint64_t)FR_UNIT_ONE) q = FR_UNIT_ONE;
        vu[c] = FR_NEG64_AT(&r->d[c]) ? (int32_t)q : -(int32_t)q;
    }
}

/* H.N for the last fk_light's light (lu is unused: its pieces are in h->ld).
 * H.N = (N.L + N.V) / |L + V|, |L + V| = 2 sqrt((1 + L.V) / 2): three dot
 * products and a reciprocal square root, no half vector. Where L.V < -1/2
 * (L and V more than 120 degrees apart) |L + V| loses bits to cancellation,
 * so the half vector is normalised as before. */
#if FK_HL_SKIP
/* Is H.N, as fk_half would form it, at most the sphere's hl_zero (so its
 * power is 0)? H.N = (N.L + N.V) / (2 sqrt((1 + L.V) / 2)) from 16-bit cuts
 * of N, L and V (V from fk_hit_at's rsqrt of |d|^2) and 16x16 products: each cut
 * vector is off by < 2^-11.7, each dot by < 2^-10.5, and the root, where
 * 1 + L.V >= 1/2 + 2^-6 (the only place this decides), moves H.N by < 2^-9.5:
 * in all < 2^-8.9, against a margin of 2^-7 (docs/numerics.md). Out of line:
 * in fk_half its temporaries crowd the registers of the path that follows. */
/* V's component cut to Q.15 (fk_half_is_zero): V's sign is d's opposite */
FR_ALWAYS_INLINE int32_t fk_half_v(int32_t dc, unsigned s, uint32_t rv)
{
    int32_t q = (int32_t)((fr_shr32((uint32_t)fr_abs32(dc), s) * rv) >> 15);   /* |d| < 2^28 */
    return dc < 0 ? q : -q;
}

FR_NOINLINE static bool fk_half_is_zero(const fk_hit *h)
{
    const int32_t margin = 1 << 8;                    /* 2^-7 in Q.15 */
    const fk_ray *r = h->ray;
    int32_t nv, lv, x, sum;
    uint32_t rv, rx, ys = h->ld.y >> 16, hn;
    unsigned ea, s, ls = h->ld.sh - 16u;
    if (h->pp->hl_zero == 0) return false;
    ea = h->ea;                                       /* a << ea in [2^62, 2^64) */
    if (ea > 34) return false;                        /* |d| < 2^15: not worth it */
    s = 17u - ea / 2;                                 /* |d_i| >> s < 2^15 */
    rv = h->ya >> 15;                                 /* 2^15 / sqrt(a 2^ea / 2^64) */
    if (rv > 0xffffu) rv = 0xffffu;                   /* (ya = 2^31): dc rv < 2^31 */
    {
        /* V = -d / |d| cut to Q.15: d_i r 2^(ea/2 - 47), i.e. -((d_i >> s) rv >> 15),
         * each a cut toward zero (the sign times the magnitude's); then the dots
         * with N and with L cut to Q.15, L = w y / 2^sh: (w >> 15)(y >> 16) >> (sh - 16).
         * V first and then each dot: GCC keeps the one loop's terms in stack
         * arrays on Thumb-1. */
        int32_t v0 = fk_half_v((int32_t)r->d[0], s, rv), v1 = fk_half_v((int32_t)r->d[1], s, rv);
        int32_t v2 = fk_half_v((int32_t)r->d[2], s, rv);
        nv = fk_cut(h->n[0], 15) * v0 + fk_cut(h->n[1], 15) * v1 + fk_cut(h->n[2], 15) * v2;
        lv = fk_cut(fk_cut(h->ld.w[0], 15) * (int32_t)ys, ls) * v0 +
             fk_cut(fk_cut(h->ld.w[1], 15) * (int32_t)ys, ls) * v1 +
             fk_cut(fk_cut(h->ld.w[2], 15) * (int32_t)ys, ls) * v2;   /* |sums| < 2^30.1 */
    }
    x = (1 << 15) + fk_cut(lv, 15);                   /* 1 + L.V, Q.15 */
    if (x < (1 << 14) + (1 << 9)) return false;       /* the half-vector case, or near it */
    sum = fk_cut((int32_t)h->nl, 15) + fk_cut(nv, 15);
    if (sum <= 0) return true;
    if (sum >= (1 << 16)) return false;               /* H.N near 1 */
    /* (1 + L.V) / 2 in Q.32 is x 2^16, clamped below 2^32 */
    rx = fr_rsqrt_p15(x >= (1 << 16) ? 0xffffffffu : (uint32_t)x << 16);
    hn = FR_MUL16U(sum, rx) >> 16;                    /* 16x16 */
    return hn + (uint32_t)margin <= h->pp->hl_zero;   /* both Q.15 */
}
#endif

FR_INLINE fk_frac fk_half_full(fk_hit *h)
{
    int64_t x, sum;
    uint32_t ry;
    int c;
    if (!h->have_v) {
        fk_view_unit(h, h->vu);
        h->nv = (int32_t)fk_dot_q30(h->n, h->vu);
        h->have_v = true;
    }
    x = FK_ONE + fr_dir_dot(&h->ld, h->vu);          /* 1 + L.V, Q.30 */
    if (x < FK_ONE / 2) {
        int64_t hv[3];
        int32_t lu2[3], hu[3];
        fr_unit3(h->lv, lu2);
        for (c = 0; c < 3; c++) hv[c] = (int64_t)lu2[c] + h->vu[c];
        fr_unit3(hv, hu);
        return fk_dot_q30(hu, h->n);
    }
    /* (1 + L.V) / 2 in Q.32 is x * 2, in [2^30, 2^32]: clamped below 2^32 */
    ry = fr_rsqrt32(x >= FK_ONE * 2 ? 0xffffffffu : (uint32_t)(x * 2));
    sum = (int64_t)h->nl + h->nv;                    /* |sum| < 2^31.1 */
    if (sum <= 0) return 0;
    return (fk_frac)((fr_umul32((uint32_t)sum, ry) + ((uint64_t)1 << 30)) >> 31);
}

/* The zero test is tried unless the sphere's last highlight was on (then this
 * pixel's likely is too, and the test would be spent): a hint, since the test
 * only answers 0 where fk_half_full's power is 0 anyway. */
FR_INLINE fk_frac fk_half(fk_hit *h, const int32_t lu[3])
{
    (void)lu;
#if FK_HL_SKIP
    {
        fk_frac hn;
        if (!FK_HL_ON(h->pp) && fk_half_is_zero(h)) return 0;
        hn = fk_half_full(h);
        FK_SET_HL_ON(h->pp, hn > ((fk_frac)h->pp->hl_zero << 15));
        return hn;
    }
#else
    return fk_half_full(h);
#endif
}

/* Is light l's highlight 0 by the sphere's cone (fk_hl_cone)? (A macro where
 * there is none: the Uno's -fno-inline would keep a function's call.) */
#if FK_HL_SKIP
FR_INLINE bool fk_hl_cone_zero(const fk_hit *h, int l)
{
    return l == 0 && h->nl <= ((int32_t)h->pp->hl_nl << 22);
}
#else
#define fk_hl_cone_zero(h, l) ((void)(h), (void)(l), false)
#endif

FR_INLINE fk_frac fk_pow(fk_frac x, uint16_t n)
{
    return fr_pow_q30((int32_t)x, n);
}

FR_INLINE void fk_acc_init(fk_acc *a, const fr_scene *s, const fr_sphere *sp,
                           const fk_prep *pp)
{
    /* coefficients <= 2^17 (Q.16): diff < 2^17 * 2^30 * (1 + lights) < 2^50 */
    /* kd sd / 2^16 rounded, both in [0, 2^17]: kd's top bits times sd, and its
     * low 16 bits' product (< 2^32 - 2^16) rounded, in 32-bit words */
#if defined(__AVR__)   /* the same, from fr_umul32 and fr_u64_rsr_up's one copy each */
    {
        uint32_t kd = (uint32_t)sp->kd, sd = (uint32_t)s->shadow_sd;
        a->kd_dark = (int32_t)fr_u64_rsr_up(fr_umul32(kd, sd), 16);
    }
#else
    a->sd = (uint32_t)s->shadow_sd;   /* kd_dark where a light is shadowed (fk_acc_diffuse) */
#endif
    (void)pp;
    a->kd = sp->kd;
    a->ks = sp->ks;
    a->color = sp->color;
    a->diff = fr_shl(sp->ka, 30);
    a->spec = 0;
}

FR_INLINE void fk_acc_diffuse(fk_acc *a, bool lit, fk_frac fctr)
{
#if !defined(__AVR__)
    if (!lit) {
        uint32_t kd = (uint32_t)a->kd, sd = a->sd;
        a->kd_dark = (int32_t)((kd >> 16) * sd + (((kd & 0xffffu) * sd + 0x8000u) >> 16));
    }
#endif
    a->diff += fr_smul32(lit ? a->kd : a->kd_dark, (int32_t)fctr);   /* kd <= 2^17, fctr <= 2^30 */
}

FR_INLINE void fk_acc_spec(fk_acc *a, fk_frac hf)
{
    a->spec += fr_smul32(a->ks * 255, (int32_t)hf);   /* ks * 255 < 2^25 */
}

FR_INLINE void fk_acc_out(const fk_acc *a, uint8_t out[3])
{
    int c;
    /* Where diff < 2 (per unit of colour; most scenes) and spec < 256 levels
     * (else it saturates): both rounded to Q.23, so colour * diff + spec is one
     * 32-bit product and sum per channel, and a sum that wraps is >= 512
     * levels (saturated). Off by <= 256 2^-24 = 2^-16 of a level from the
     * Q.46 sum (docs/numerics.md). */
    if ((uint64_t)a->diff < ((uint64_t)1 << 47) && (uint64_t)a->spec < ((uint64_t)1 << 54)) {
#if defined(__AVR__)   /* the same, fr_u64_rsr_up's one copy for 64-bit library adds and shifts */
        uint32_t d23 = fr_u64_rsr_up((uint64_t)a->diff, 23), s23 = fr_u64_rsr_up((uint64_t)a->spec, 23);
#else
        uint32_t d23 = (uint32_t)(((uint64_t)a->diff + ((uint64_t)1 << 22)) >> 23);   /* <= 2^24 */
        uint32_t s23 = (uint32_t)(((uint64_t)a->spec + ((uint64_t)1 << 22)) >> 23);   /* <= 2^31 */
#endif
        FR_UNROLL3
        for (c = 0; c < 3; c++) {
            uint32_t cd = a->color[c] * d23, v = cd + s23;                 /* cd < 2^32 */
            /* wrapped, or at least 255.5 levels: saturated */
            /* (fr_shr32: byte moves on the AVR, where >> 23 is a loop of 23 bits) */
            out[c] = (uint8_t)(v < cd || v >= 0x7fc00000u ? 255u : fr_shr32(v + ((uint32_t)1 << 22), 23));
        }
        return;
    }
    for (c = 0; c < 3; c++) {
        /* colour * diff < 2^58, spec < 2^57: both >= 0; the product by words
         * (a 64-bit multiply is a libgcc call on the M0) */
        uint64_t d = (uint64_t)a->diff;
        uint64_t cd = fr_umul32((uint32_t)d, a->color[c]) + ((uint64_t)((uint32_t)(d >> 32) * a->color[c]) << 32);
        uint64_t v = (cd + (uint64_t)a->spec + ((uint64_t)1 << 45)) >> 46;
        out[c] = (uint8_t)(v > 255 ? 255 : v);
    }
}

/* --- shadow segments (docs/numerics.md, "Shadow segments and the ε window") ---
 * The direction keeps Q.16 (its far end is the light: a light on a surface
 * needs it) unless the segment is longer than 4096 units. */

/* light: the segment's far end, which d16 = light - a reaches (Q.12); a the
 * origin, or NULL for plane pixel (i, j). Only copies: a segment whose
 * candidates are all culled by their boxes needs nothing else (fk_seg_ready
 * makes the rest on the first test). */
#if defined(__AVR__)   /* in line in its two callers: its seven arguments took a register save */
FR_ALWAYS_INLINE void fk_seg_init(fk_seg *g, const int64_t *a, uint16_t i, uint16_t j,
                                  const int64_t d16[3], const int32_t *light, const fr_dir *dir)
#else
FR_INLINE void fk_seg_init(fk_seg *g, const int64_t *a, uint16_t i, uint16_t j,
                           const int64_t d16[3], const int32_t *light, const fr_dir *dir)
#endif
{
    int k;
    g->a = a;
    g->ai = i;
    g->aj = j;
    FR_UNROLL3
    for (k = 0; k < 3; k++) g->d[k] = d16[k];
    g->light = light;
    g->w30 = dir ? dir->w : NULL;
    g->dbits = dir ? dir->bits : 0u;
    g->ready = false;
}

FR_INLINE void fk_seg_ready(fk_seg *g)
{
    uint64_t big = 0;
    uint32_t top = 0, big22;
    unsigned bits;
    int k;
    g->ready = true;
    g->sd = 0;
    if (g->w30) {
        /* fr_dir3 measured d: big < 2^dbits, the same sd as from big itself,
         * and 2^(dbits - 22) >= big >> 22 for the margin (a wider one) */
        bits = g->dbits;
        if (bits > 28) g->sd = bits - 28u;
        big22 = bits >= 22 ? (uint32_t)1 << (bits - 22) : 0u;
    } else {
        FR_UNROLL3
        for (k = 0; k < 3; k++) {
            uint64_t m = FR_NEG64_AT(&g->d[k]) ? (uint64_t)0 - (uint64_t)g->d[k] : (uint64_t)g->d[k];
            if (m > big) big = m;
        }
        if (big >= ((uint64_t)1 << 28)) g->sd = 36u - fr_clz64(big);   /* big >> sd < 2^28 */
        big22 = fr_top32(big, 10);                 /* (uint32_t)(big >> 22) */
    }
    if (g->sd) for (k = 0; k < 3; k++) g->d[k] = fr_asr(g->d[k], g->sd);
    g->dd = -1;     /* most segments miss every candidate: neither |d|^2 ... */
    g->len8 = -1;   /* ... nor its root is needed (fk_seg_dd) */
    /* the direction in 14 bits for fk_seg_misses (top component in [2^13, 2^14)),
     * each component d's own cut toward zero: from fr_dir3's 30-bit cut of the
     * same d where the hit made one (its top is in [2^29, 2^30)) */
    g->vv = 0;
    if (g->w30) {
        FR_UNROLL3
        for (k = 0; k < 3; k++) g->v[k] = (int16_t)fk_cut(g->w30[k], 16);
    } else {
        FR_UNROLL3
        for (k = 0; k < 3; k++) {
            uint32_t m = FR_NEG64_AT(&g->d[k]) ? 0u - (uint32_t)g->d[k] : (uint32_t)g->d[k];
            if (m > top) top = m;
        }
        if (top == 0) return;                   /* a point: no direction to filter by */
        bits = 32u - FR_CLZ32(top);
        FR_UNROLL3
        for (k = 0; k < 3; k++) {
            int32_t dk = (int32_t)g->d[k];
            g->v[k] = (int16_t)(bits > 14 ? fk_cut(dk, bits - 14)
                                          : (int32_t)((uint32_t)dk << (14 - bits)));   /* exact */
        }
    }
#if defined(__AVR__)   /* v^2 = |v|^2 by the in-line product, where each was a call */
    for (k = 0; k < 3; k++) {
        uint16_t m = (uint16_t)(g->v[k] < 0 ? -g->v[k] : g->v[k]);   /* |v| < 2^14 */
        g->vv += FR_MUL16U_NOW(m, m);
    }
#else
    FR_UNROLL3
    for (k = 0; k < 3; k++) g->vv += (uint32_t)FR_MUL16S(g->v[k], g->v[k]);   /* < 3 * 2^28 */
#endif
    /* what the margin owes the segment: its far end misses the light by
     * < 2^sd Q.16 units when d was cut (sd > 0), and fk_seg_hits rounds the
     * sphere's offset by 2^sh Q.16 units, sh from |a - C| <= |d16| + |C - L| */
    g->slack = 16u + (g->sd ? 1u << g->sd : 0u) + big22;
}

/* |d|^2, made on the first exact test (|d| < 2^28) */
FR_INLINE int64_t fk_seg_dd(fk_seg *g)
{
    if (g->dd < 0) g->dd = fk_dot3s(g->d, g->d);
    return g->dd;
}

FR_INLINE void fk_seg_from_hit(fk_seg *g, const fr_scene *s, const fk_frame *f,
                               const fk_hit *h, int l)
{
    (void)f;
    fk_seg_init(g, h->p, 0, 0, h->lv, s->lights[l], &h->ld);
#if FK_HIT_FAR
    g->mc = (fk_mcache *)&h->ray->mc;   /* the row's ray is writable: fr_render_row's */
#endif
}

#if FK_NEAR_CULL
/* The far-sphere cull (docs/numerics.md) on a hit's fr_dir pieces alone, before
 * any segment is made: near y > 2^E (1 + 2^-26), E = bits + sh - 4, proves
 * near > |d|. fk_hit_far_bound is the part the candidates share, a top word:
 * with t = 2^(E-32) (E in [32, 63]), top32(near y) > t + (t >> 26) gives
 * near y >= (t + (t >> 26) + 1) 2^32 > 2^E + 2^(E-26) (E < 58: the 2^32 covers
 * 2^(E-26); else t >> 26 is 2^(E-58), exactly). Other E (a segment under 2^-10
 * units or past the range), and lights but 0, reject nothing: ~0. */
FR_INLINE uint32_t fk_hit_far_bound(const fk_hit *h, int l)
{
    unsigned e = h->ld.bits + h->ld.sh - 4u;
    uint32_t t;
    if (l != 0 || e < 32 || e > 63) return ~(uint32_t)0;
    t = (uint32_t)1 << (e - 32);
    return t + (t >> 26);
}

/* sphere pp wholly farther from the light than hit h: it cannot block h's
 * segment. Where pp's near is within a unit of the hit sphere's own, the
 * product is not formed: |d| >= D - R - e_p > near + 4095 of h's sphere (Q.12,
 * fk_prep_sphere), so the test could not pass. */
FR_INLINE bool fk_hit_far(const fk_hit *h, uint32_t bound, const fk_prep *pp)
{
    return pp->near > h->pp->near + 4095u && fr_hi32(fr_umul32(pp->near, h->ld.y)) > bound;
}

/* The same cull once per frame, for every lit point of a sphere at once
 * (docs/numerics.md, "The far-sphere cull"): an outer hit p of sphere k whose
 * N.L is above 0 has |L - p| < sqrt(D^2 - R^2 + 2 R e_p) + 2 e_p + 2^-19 R
 * (D = |C - L|, e_p < 2^-12 units p's distance from the sphere, which N's
 * clamp to 1 may add to N.L's error, otherwise far below 2^-20), at most
 * F = isqrt(D^2 - R^2 + 2R) + 4 + (R >> 19) in Q.12. Every
 * other sphere with near > F then fails fk_hit_far at every such hit, and so
 * the exact test: bit k of clear says so of them all (spheres k < 32). */
FR_INLINE void fk_frame_prep(const fr_scene *s, fk_frame *f, const fk_prep *prep)
{
    int k, q, c;
    f->clear = 0;
    if (s->nlights == 0) return;
    for (k = 0; k < s->nspheres && k < 32; k++) {
        const fr_sphere *sp = &s->spheres[k];
        uint64_t dd = 0, rr = fr_umul32((uint32_t)sp->radius, (uint32_t)sp->radius);
        uint32_t far;
        for (c = 0; c < 3; c++) {
            int32_t u = sp->center[c] - s->lights[0][c];
            uint32_t mu = u < 0 ? 0u - (uint32_t)u : (uint32_t)u;
            dd += fr_umul32(mu, mu);                     /* < 2^58 */
        }
        if (dd <= rr) continue;                          /* the light inside or on k */
        far = fr_isqrt64(dd - rr + 2u * (uint32_t)sp->radius) + 4u + ((uint32_t)sp->radius >> 19);
        for (q = 0; q < s->nspheres; q++)
            if (q != k && prep[q].near <= far) break;
        if (q == s->nspheres) f->clear |= (uint32_t)1 << k;
    }
}

/* hit (k, inner) lit by light l needs no segment test: fk_frame_prep's bit */
FR_INLINE bool fk_hit_clear(const fk_frame *f, int l, int k, bool inner)
{
    return l == 0 && !inner && k < 32 && ((f->clear >> k) & 1u);
}
#endif

FR_INLINE void fk_seg_from_bg(fk_seg *g, const fr_scene *s, const fk_frame *f, int l,
                              uint16_t i, uint16_t j)
{
    int64_t d[3];
    (void)f;
    d[0] = fr_shl(s->lights[l][0] - (int64_t)i * FR_COORD_ONE, FK_TO_Q16);
    d[1] = fr_shl(s->lights[l][1] - (int64_t)j * FR_COORD_ONE, FK_TO_Q16);
    d[2] = fr_shl(s->lights[l][2], FK_TO_Q16);
    fk_seg_init(g, NULL, i, j, d, s->lights[l], NULL);
#if FK_HIT_FAR
    g->mc = NULL;
#endif
}

/* component k of the segment's origin, Q.16 */
FR_INLINE int64_t fk_seg_a(const fk_seg *g, int k)
{
    if (g->a) return g->a[k];
    return k == 2 ? 0 : (int64_t)(k ? g->aj : g->ai) << 16;
}

/* A conservative reject in 32-bit products, before the exact test: the
 * segment cannot meet the sphere when the line through the light along d
 * passes farther than R + M from its centre. With u = C - L cut to 14 bits
 * (u16 = u / 2^k) and v = d cut to 14 bits, the distance is |u16 x v| / |v|
 * in units of 2^k. Cutting u and v moves it by < 11.2 units (|e_u| < sqrt 3,
 * |u16| |v - v_true| / |v| <= sqrt 3 * 2^14 * sqrt 3 / 2^13, and x >> 14 adds
 * < 2 sqrt 3), i.e. < top(u) / 2^9.5 for k > 0 and < 11.2 for k = 0; M takes
 * top(u) / 2^8 (2^9 off the AVR) + 16 plus the segment's own slack (fk_seg_init), so a sphere
 * the exact test would find is never rejected. FR_NO_CULLING turns it off,
 * so the pipeline test compares with and without it. */
/* On the AVR the same test in assembly (fr_fixed.c's fr_avr_seg_misses, from
 * the sphere's centre and radius, the light, and the segment's v, vv and slack,
 * which follow each other in fk_seg); the C is kept as fk_seg_misses_ref for
 * tests/c/avr_arith_tests.c to compare with (FR_AVR_REF). */
#if defined(__AVR__) && defined(__AVR_HAVE_MUL__) && !defined(FR_NO_CULLING)
#define FK_AVR_SEG_MISSES 1
#define FK_SEG_MISSES_C fk_seg_misses_ref
#else
#define FK_AVR_SEG_MISSES 0
#define FK_SEG_MISSES_C fk_seg_misses
#endif
#if !defined(__AVR__) && !defined(FR_NO_CULLING)
/* |(u x v) >> 14|^2 for the 14-bit cuts u (C - L) and v (the segment's d):
 * products < 2^28 (|u|, |v| < 2^14: 16-bit factors), differences < 2^29, and
 * each |x >> 14| < 2^15; a cut toward zero is the sign times the magnitude's,
 * and only the magnitude is read (the AVR's form in its own words below) */
FR_ALWAYS_INLINE uint32_t fk_cross14_sq(int32_t u0, int32_t u1, int32_t u2, const int16_t v[3])
{
    uint32_t e0 = (uint32_t)fr_abs32(FR_MUL16S(u1, v[2]) - FR_MUL16S(u2, v[1])) >> 14;
    uint32_t e1 = (uint32_t)fr_abs32(FR_MUL16S(u2, v[0]) - FR_MUL16S(u0, v[2])) >> 14;
    uint32_t e2 = (uint32_t)fr_abs32(FR_MUL16S(u0, v[1]) - FR_MUL16S(u1, v[0])) >> 14;
    return FR_MUL16U(e0, e0) + FR_MUL16U(e1, e1) + FR_MUL16U(e2, e2);
}
#endif

#if FK_HIT_FAR
FR_INLINE bool fk_seg_misses_plain(const fk_seg *g, const fr_sphere *sp);

/* C - L for sphere sp and the light: cut to 14 bits (k) and top >> 9, as
 * fk_seg_misses forms them (all 0 for the light at the centre, which then
 * rejects nothing either way: u x v = 0) */
FR_INLINE void fk_mcache_fill(fk_mcache *mc, const fr_sphere *sp, const int32_t *light)
{
    int32_t u[3];
    uint32_t top = 0;
    unsigned k = 0;
    int c;
    FR_UNROLL3
    for (c = 0; c < 3; c++) {
        uint32_t m;
        u[c] = sp->center[c] - light[c];             /* |u| < 2^28 */
        m = u[c] < 0 ? 0u - (uint32_t)u[c] : (uint32_t)u[c];
        if (m > top) top = m;
    }
    if (top != 0 && 32u - FR_CLZ32(top) > 14) k = 18u - FR_CLZ32(top);
    FR_UNROLL3
    for (c = 0; c < 3; c++) {   /* a cut toward zero, as the AVR's */
        uint32_t q = (u[c] < 0 ? 0u - (uint32_t)u[c] : (uint32_t)u[c]) >> k;
        mc->u[c] = (int16_t)(u[c] < 0 ? -(int32_t)q : (int32_t)q);
    }
    mc->k = (uint8_t)k;
    mc->top9 = top >> 9;
    mc->sp = sp;
    mc->light = light;
}

/* fk_seg_misses off the AVR with FK_HIT_FAR: the same test, its sphere's and
 * light's part from the row's cache (fk_mcache) where the pair is the last one */
FR_INLINE bool fk_seg_misses(const fk_seg *g, const fr_sphere *sp)
{
#ifndef FR_NO_CULLING
    fk_mcache *mc = g->mc;
    uint32_t xx, rho;
    unsigned k;
    if (mc == NULL) return fk_seg_misses_plain(g, sp);   /* (a plane pixel's: no row cache) */
    if (g->vv == 0) return false;
    if (mc->sp != sp || mc->light != g->light) fk_mcache_fill(mc, sp, g->light);
    k = mc->k;
    /* top / 2^9 - 1 > top / 2^9.5 for top >= 2^14 (k > 0): half the AVR's
     * margin, which its assembly keeps (fr_avr_seg_misses), still covers the cuts */
    rho = (((uint32_t)sp->radius + mc->top9 + g->slack) >> k) + 1u;   /* R + M, units of 2^k, up */
    if (rho >= (uint32_t)1 << 15) return false;      /* a sphere as big as its distance */
    xx = fk_cross14_sq(mc->u[0], mc->u[1], mc->u[2], g->v);
    /* |x >> 14| 2^14 / |v| > rho  <=>  xx 2^28 > rho^2 vv */
    return xx > fr_top32(fr_umul32(FR_MUL16U(rho, rho), g->vv), 4);   /* the product < 2^60 */
#else
    (void)g; (void)sp;
    return false;
#endif
}
#endif

#if !FK_AVR_SEG_MISSES || defined(FR_AVR_REF)
#if FK_HIT_FAR
FR_INLINE bool fk_seg_misses_plain(const fk_seg *g, const fr_sphere *sp)
#else
FR_INLINE bool FK_SEG_MISSES_C(const fk_seg *g, const fr_sphere *sp)
#endif
{
#ifndef FR_NO_CULLING
    int32_t u[3];
#if defined(__AVR__)
    int32_t x[3];
#endif
    uint32_t top = 0, xx = 0, rho, mar;
    unsigned bits, k = 0;
    int c;
    if (g->vv == 0) return false;
    FR_UNROLL3
    for (c = 0; c < 3; c++) {
        uint32_t m;
        u[c] = sp->center[c] - g->light[c];          /* |u| < 2^28 */
        m = u[c] < 0 ? 0u - (uint32_t)u[c] : (uint32_t)u[c];
        if (m > top) top = m;
    }
    if (top == 0) return false;                      /* the light at the centre */
    bits = 32u - FR_CLZ32(top);
#if defined(__AVR__)
    if (bits > 14) {
        k = bits - 14;
        for (c = 0; c < 3; c++) u[c] = fk_cut(u[c], k);
    }
    /* products < 2^28 (|u|, |v| < 2^14: 16-bit factors), differences < 2^29;
     * then |x >> 14|^2 < 9 * 2^28 */
    x[0] = fk_cut(FR_MUL16S(u[1], g->v[2]) - FR_MUL16S(u[2], g->v[1]), 14);
    x[1] = fk_cut(FR_MUL16S(u[2], g->v[0]) - FR_MUL16S(u[0], g->v[2]), 14);
    x[2] = fk_cut(FR_MUL16S(u[0], g->v[1]) - FR_MUL16S(u[1], g->v[0]), 14);
    for (c = 0; c < 3; c++) {   /* |x| < 2^15 */
        uint32_t m = (uint32_t)fr_abs32(x[c]);
        xx += FR_MUL16U(m, m);
    }
    mar = (top >> 8) + g->slack;
    rho = (((uint32_t)sp->radius + mar) >> k) + 1u;  /* R + M in units of 2^k, rounded up */
    if (rho >= (uint32_t)1 << 15) return false;      /* a sphere as big as its distance */
#else
    if (bits > 14) k = bits - 14;
    /* top / 2^9 - 1 > top / 2^9.5 for top >= 2^14 (k > 0): half the AVR's
     * margin, which its assembly keeps (fr_avr_seg_misses), still covers the cuts */
    mar = (top >> 9) + g->slack;
    rho = (((uint32_t)sp->radius + mar) >> k) + 1u;  /* R + M in units of 2^k, rounded up */
    if (rho >= (uint32_t)1 << 15) return false;      /* a sphere as big as its distance */
    /* the same integers as the AVR's form: a cut toward zero is the sign
     * times the magnitude's, and only |x >> 14| is read */
    if (k) {
        FR_UNROLL3
        for (c = 0; c < 3; c++) {
            uint32_t q = (u[c] < 0 ? 0u - (uint32_t)u[c] : (uint32_t)u[c]) >> k;
            u[c] = u[c] < 0 ? -(int32_t)q : (int32_t)q;
        }
    }
    xx = fk_cross14_sq(u[0], u[1], u[2], g->v);
#endif
    /* |x >> 14| 2^14 / |v| > rho  <=>  xx 2^28 > rho^2 vv */
    return xx > fr_top32(fr_umul32(FR_MUL16U(rho, rho), g->vv), 4);   /* the product < 2^60 */
#else
    (void)g; (void)sp;
    return false;
#endif
}
#endif
#if FK_AVR_SEG_MISSES
uint8_t fr_avr_seg_misses(const int32_t *cr, const int32_t *light, const int16_t *gv);

FR_INLINE bool fk_seg_misses(const fk_seg *g, const fr_sphere *sp)
{
    (void)sizeof(char[offsetof(fr_sphere, center) == 0 && offsetof(fr_sphere, radius) == 12 &&
                      offsetof(fk_seg, vv) == offsetof(fk_seg, v) + 6 &&
                      offsetof(fk_seg, slack) == offsetof(fk_seg, v) + 10 ? 1 : -1]);
    return fr_avr_seg_misses(sp->center, g->light, g->v) != 0;
}
#endif

/* Does sphere sp have a root t in (eps/|d|, 1 - eps/|d|) on the segment?
 * The origin's offset from the sphere decides self-shadow acne, so it is kept
 * in Q.16 and only scaled down, by sh bits, for spheres so large or far that
 * it would not fit 25 bits. With d in Q.D (D = 16 - sd) and m in Q.M
 * (M = 16 - sh), roots are u = -d.m +- sqrt(disc) in Q.(D+M), and the window
 * is (lo, hi) with lo = |d|_QD * 2^(M-8) and hi = |d|^2 * 2^(M-D) - lo. */
/* fk_seg_hits's first half: the sphere's offset from the origin (scaled by
 * 2^-sh), d.m and c = |m|^2 - R^2; false where the roots are known to lie
 * behind the origin. Its own function on the AVR (FR_FAST_INLINE), so its
 * temporaries leave the stack before the discriminant's are made. */
FR_FAST_INLINE bool fk_seg_quad(const fk_seg *g, const fr_sphere *sp, int64_t *bh_out,
                                int64_t *c_out, unsigned *sh_out)
{
    int64_t m[3], bh, c, big;
    int64_t rad = fr_shl(sp->radius, FK_TO_Q16);
    unsigned sh = 0;
    int k;
    big = rad;
    FR_UNROLL3
    for (k = 0; k < 3; k++) {
        m[k] = fk_seg_a(g, k) - fr_shl(sp->center[k], FK_TO_Q16);
        if (m[k] > big) big = m[k];
        if (-m[k] > big) big = -m[k];
    }
    if (big >= ((int64_t)1 << 25)) {
        sh = 39u - fr_clz64((uint64_t)big);       /* big >> sh < 2^25 */
        for (k = 0; k < 3; k++) m[k] = fr_asr(m[k], sh);
        rad >>= sh;
    }
    bh = fk_dot3s(g->d, m);          /* |d| < 2^28, |m|, rad < 2^25 */
    /* both roots behind the origin: g(0) > 0 and the vertex behind it. A
     * component of m beyond the radius already says g(0) > 0. */
    if (bh >= 0 && (m[0] > rad || -m[0] > rad || m[1] > rad || -m[1] > rad ||
                    m[2] > rad || -m[2] > rad)) return false;
    c = fk_dot3s(m, m) - fr_smul32((int32_t)rad, (int32_t)rad);
    if (c > 0 && bh >= 0) return false;
    *bh_out = bh;
    *c_out = c;
    *sh_out = sh;
    return true;
}

/* Without the far-sphere cull, fk_seg_hits itself, filters first. On the AVR
 * and with FK_HIT_FAR the exact test alone (fk_seg_exact), a function of its
 * own under the filters (fk_seg_hits below: in line in segment_blocked on the
 * AVR, on its own elsewhere), so the most frequent answer (fk_seg_misses's)
 * returns without the full register save of this one's 64-bit temporaries. */
#if defined(__AVR__) || FK_HIT_FAR
#define FK_SEG_EXACT 1
#else
#define FK_SEG_EXACT 0
#endif
#if FK_SEG_EXACT
FR_NOINLINE static bool fk_seg_exact(fk_seg *g, const fr_sphere *sp)
#else
FR_INLINE bool fk_seg_hits(fk_seg *g, const fr_sphere *sp, const fk_prep *pp)
#endif
{
    int64_t bh, c, sq, u0, u1, lo, hi;
    unsigned sh;
    fr_i128 disc;
#if !FK_SEG_EXACT
    (void)pp;
    if (!g->ready) fk_seg_ready(g);
    if (fk_seg_misses(g, sp)) return false;
#endif
    if (!fk_seg_quad(g, sp, &bh, &c, &sh)) return false;
    disc = fk_disc(bh, fk_seg_dd(g), c);
    if (fr_i128_neg_p(disc)) return false;
    sq = (int64_t)fr_isqrt128(disc);
    if (g->len8 < 0) g->len8 = (int32_t)fr_isqrt64((uint64_t)g->dd);
    /* len8, dd >= 0: plain shifts (fr_shl's product would be a call on the M0) */
    lo = (int64_t)((uint64_t)g->len8 << (8 - sh));
    hi = (int64_t)(g->sd >= sh ? (uint64_t)g->dd << (g->sd - sh) : (uint64_t)g->dd >> (sh - g->sd)) - lo;
    u0 = -bh - sq;
    u1 = -bh + sq;
    return (u0 > lo && u0 < hi) || (u1 > lo && u1 < hi);
}

#if defined(__AVR__)
FR_ALWAYS_INLINE bool fk_seg_hits(fk_seg *g, const fr_sphere *sp, const fk_prep *pp)
#elif FK_SEG_EXACT
FR_INLINE bool fk_seg_hits(fk_seg *g, const fr_sphere *sp, const fk_prep *pp)
#endif
#if FK_SEG_EXACT
{
    (void)pp;   /* (the far-sphere cull is fk_hit_far's, before the segment is made) */
    if (!g->ready) fk_seg_ready(g);
    if (fk_seg_misses(g, sp)) return false;
    return fk_seg_exact(g, sp);
}
#endif

/* --- plane shadows by runs (fr_render.c and fr_run.h, FK_PLANE_RUNS) ---
 * For a plane point X and a sphere strictly between the plane and the light
 * (by a world unit), fk_seg_hits above says "blocked" exactly when its
 * discriminant disc = bh^2 - dd c >= 0: then both roots lie in (0, 1) with
 * room to spare against the eps window, and bh < 0. By Lagrange's identity
 * disc = dd R^2 - |d x u|^2 (d = L - X, u = L - C = d + m), and along a row
 * only d.x = s = L.x - x changes (Q.16; a pixel is 2^16), so
 *     disc = alpha s^2 + beta s + gamma,   alpha = R^2 - u.y^2 - u.z^2,
 *     beta = 2 u.x (d.z u.z + d.y u.y),    gamma = (R^2 - u.x^2)(d.y^2 + d.z^2) - (d.y u.z - d.z u.y)^2,
 * the same integers, exactly, wherever fk_seg_hits would scale nothing
 * (sd = sh = 0: the bounds fk_run_setup checks at the footprint's ends).
 * u.z > R (the sphere is below the light by more than its radius) makes
 * alpha < 0: disc is concave in x, its pixels with disc >= 0 are one run, and
 * the decision is bit-identical to the segment test's. */
#define FK_RUN_NONE INT16_MIN      /* no run: the segment test decides */

typedef struct {
    int64_t alpha, p;        /* alpha < 0; p = L.x in Q.16, so s = p - 2^16 x */
    fr_i128 beta, gamma;
} fk_run;

typedef fr_i128 fk_run_val;

/* disc at pixel x of the set-up row: (alpha s + beta) s + gamma, < 2^118 */
FR_INLINE void fk_run_at(const fk_run *g, int32_t x, fk_run_val *v)
{
    int64_t s = g->p - fr_shl(x, 16);                    /* |s| < 2^28 */
    uint32_t ms = s < 0 ? (uint32_t)-s : (uint32_t)s;
    fr_i128 t = fr_i128_add(fr_mul128(g->alpha, s), g->beta);   /* < 2^88 */
    t = fr_i128_mul_u32(t, ms);
    *v = fr_i128_add(s < 0 ? fr_i128_neg(t) : t, g->gamma);
}

FR_INLINE bool fk_run_nonneg(const fk_run_val *v) { return !fr_i128_neg_p(*v); }

/* the difference of two values < 2^118 fits */
FR_INLINE bool fk_run_gt(const fk_run_val *a, const fk_run_val *b)
{
    return fr_i128_neg_p(fr_i128_sub(*b, *a));
}

/* Row j's disc for light L and sphere sp over pixels [x0, x1]; false where a
 * run does not decide (the sphere not a world unit clear of the plane and the
 * light, or a bound the segment test would scale for). */
FR_INLINE bool fk_run_setup(const int32_t *L, const fr_sphere *sp, int32_t x0, int32_t x1,
                             int32_t j, fk_run *g)
{
    const int64_t lim_d = (int64_t)1 << 28, lim_m = (int64_t)1 << 25;
    int64_t zlo = (int64_t)sp->center[2] - sp->radius, zhi = (int64_t)sp->center[2] + sp->radius;
    int64_t rad = fr_shl(sp->radius, FK_TO_Q16), u[3], dy, dz, r2, du;
    int k;
    if (zlo < FR_COORD_ONE || zhi > (int64_t)L[2] - FR_COORD_ONE) return false;
    /* fk_seg_from_bg and fk_seg_hits would scale nothing (sd = sh = 0) on
     * [x0, x1]: |d| < 2^28 and |m|, R < 2^25 in Q.16; each is linear in x,
     * so the ends decide. Then |u| = |d + m| < 2^29. */
    dy = fr_shl(L[1] - (int64_t)j * FR_COORD_ONE, FK_TO_Q16);
    dz = fr_shl(L[2], FK_TO_Q16);
    if (!fk_abs_below(rad, lim_m) || !fk_abs_below(fr_shl(sp->center[2], FK_TO_Q16), lim_m) ||
        !fk_abs_below(fr_shl(j, 16) - fr_shl(sp->center[1], FK_TO_Q16), lim_m) ||
        !fk_abs_below(dy, lim_d) || !fk_abs_below(dz, lim_d)) return false;
    for (k = 0; k < 2; k++) {
        int64_t x = k ? x1 : x0;
        if (!fk_abs_below(fr_shl(x, 16) - fr_shl(sp->center[0], FK_TO_Q16), lim_m) ||
            !fk_abs_below(fr_shl(L[0] - x * FR_COORD_ONE, FK_TO_Q16), lim_d)) return false;
    }
    for (k = 0; k < 3; k++) u[k] = fr_shl(L[k] - (int64_t)sp->center[k], FK_TO_Q16);
    r2 = fr_smul32((int32_t)rad, (int32_t)rad);
    g->alpha = r2 - fr_smul32((int32_t)u[1], (int32_t)u[1]) - fr_smul32((int32_t)u[2], (int32_t)u[2]);
    if (g->alpha >= 0) return false;   /* u.z > R: never, but the walk needs it */
    g->p = fr_shl(L[0], FK_TO_Q16);
    /* |d.z u.z + d.y u.y| < 2^58, |2 u.x| < 2^30; (R^2 - u.x^2) < 2^58,
     * d.y^2 + d.z^2 < 2^57, |d.y u.z - d.z u.y| < 2^58 */
    g->beta = fr_mul128(fr_smul32((int32_t)dz, (int32_t)u[2]) + fr_smul32((int32_t)dy, (int32_t)u[1]),
                        2 * u[0]);
    du = fr_smul32((int32_t)dy, (int32_t)u[2]) - fr_smul32((int32_t)dz, (int32_t)u[1]);
    g->gamma = fr_i128_sub(fr_mul128(r2 - fr_smul32((int32_t)u[0], (int32_t)u[0]),
                                     fr_smul32((int32_t)dy, (int32_t)dy) + fr_smul32((int32_t)dz, (int32_t)dz)),
                           fr_mul128(du, du));
    return true;
}

#include "fr_run.h"

#endif
