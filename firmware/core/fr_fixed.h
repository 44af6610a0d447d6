/* fr_fixed.h - every number format of the fx64 profile, and the exact wide
 * arithmetic the intersection test is built on.
 *
 * Formats (docs/numerics.md derives the bounds quoted here):
 *   world coordinate, radius   Q.12 in int32  |x| <= 30000*4096 < 2^27
 *   coefficient ka kd ks f sd  Q.16 in int32  0 <= k <= 2*65536
 *   unit vector component      Q.30 in int32  |u| <= 2^30
 *   products of two Q.12       Q.24 in int64  |p| < 2^60
 *   discriminant               Q.48 in fr_i128 (exact), |D| < 2^115
 *   hit points                 Q.16 in int64
 *
 * Signed overflow and shifts of negative values are undefined or
 * implementation-defined in C99, so every shift of a signed value goes through
 * fr_asr / fr_shl below, and every product is bounded by the table above. */
#ifndef FR_FIXED_H
#define FR_FIXED_H

#include "fr_util.h"

#define FR_COORD_FRAC 12
#define FR_COORD_ONE  (1L << FR_COORD_FRAC)
#define FR_COEF_FRAC  16
#define FR_COEF_ONE   (1L << FR_COEF_FRAC)
#define FR_UNIT_FRAC  30
#define FR_UNIT_ONE   ((int32_t)1 << FR_UNIT_FRAC)
/* Largest |coordinate| and radius the profile accepts, in coordinate units (Q.FR_COORD_FRAC). */
#define FR_COORD_MAX  (30000L * FR_COORD_ONE)

/* Floor division by 2^s for any sign: arithmetic shift without relying on
 * implementation-defined behaviour. */
FR_INLINE int64_t fr_asr(int64_t x, unsigned s)
{
    if (x >= 0) return (int64_t)((uint64_t)x >> s);
    return -(int64_t)(((uint64_t)(-(x + 1)) >> s)) - 1;
}

/* Round-to-nearest division by 2^s (ties toward +inf), s >= 1. */
FR_INLINE int64_t fr_rsr(int64_t x, unsigned s)
{
    return fr_asr(x + ((int64_t)1 << (s - 1)), s);
}

/* x * 2^s, for |x| * 2^s < 2^63 (left shift of a negative value is UB). */
FR_INLINE int64_t fr_shl(int64_t x, unsigned s)
{
    return x * ((int64_t)1 << s);
}

/* A signed 128-bit integer, two's complement in two 64-bit halves. C99 has
 * no portable __int128, and the discriminant of the exact intersection test
 * needs ~103 bits. */
typedef struct {
    uint64_t lo;
    uint64_t hi;
} fr_i128;

FR_INLINE fr_i128 fr_i128_add(fr_i128 a, fr_i128 b)
{
    fr_i128 r;
    r.lo = a.lo + b.lo;
    r.hi = a.hi + b.hi + (r.lo < a.lo ? 1u : 0u);
    return r;
}

FR_INLINE fr_i128 fr_i128_neg(fr_i128 a)
{
    fr_i128 r;
    r.lo = ~a.lo + 1u;
    r.hi = ~a.hi + (r.lo == 0 ? 1u : 0u);
    return r;
}

FR_INLINE fr_i128 fr_i128_sub(fr_i128 a, fr_i128 b)
{
    return fr_i128_add(a, fr_i128_neg(b));
}

FR_INLINE bool fr_i128_neg_p(fr_i128 a) { return (a.hi >> 63) != 0; }

FR_INLINE fr_i128 fr_i128_from(int64_t x)
{
    fr_i128 r;
    r.lo = (uint64_t)x;
    r.hi = x < 0 ? ~(uint64_t)0 : 0u;
    return r;
}

/* Exact 32x32 -> 64 products (FR_SLOW_WIDE_MUL in fr_util.h says why they
 * are not always a plain cast). */
#if FR_SLOW_WIDE_MUL
FR_ALWAYS_INLINE uint64_t fr_umul32(uint32_t a, uint32_t b)
{
    uint32_t a0 = a & 0xffffu, a1 = a >> 16, b0 = b & 0xffffu, b1 = b >> 16;
    /* the high word from the three upper partial products and the carries
     * of the middle column; the low word is the plain 32-bit product */
    uint32_t mid = a0 * b1 + ((a0 * b0) >> 16);     /* < 2^32 */
    uint32_t mid2 = a1 * b0 + (mid & 0xffffu);      /* < 2^32 */
    uint32_t hi = a1 * b1 + (mid >> 16) + (mid2 >> 16);
    return ((uint64_t)hi << 32) | (uint32_t)(a * b);
}

/* In two's complement a = ua - 2^32 [a < 0], so modulo 2^64
 * a b = ua ub - 2^32 (ub [a < 0] + ua [b < 0]): the unsigned product of the
 * bit patterns with its high word corrected, no magnitudes and no negation. */
FR_ALWAYS_INLINE int64_t fr_smul32(int32_t a, int32_t b)
{
    uint32_t ua = (uint32_t)a, ub = (uint32_t)b;
    uint64_t p = fr_umul32(ua, ub);
    uint32_t hi = (uint32_t)(p >> 32) - (a < 0 ? ub : 0u) - (b < 0 ? ua : 0u);
    uint64_t u = ((uint64_t)hi << 32) | (uint32_t)p;
    /* the pattern as int64 without an implementation-defined conversion */
    return u >> 63 ? -(int64_t)~u - 1 : (int64_t)u;
}
#else
FR_INLINE uint64_t fr_umul32(uint32_t a, uint32_t b) { return (uint64_t)a * b; }
FR_INLINE int64_t fr_smul32(int32_t a, int32_t b) { return (int64_t)a * b; }
#endif

/* (x + 2^(s-1)) >> s for 1 <= s <= 32 and a result below 2^32, in 32-bit
 * shifts: a 64-bit shift by a variable amount is a libgcc call on the M0. */
FR_ALWAYS_INLINE uint32_t fr_round_shr32(uint64_t x, unsigned s)
{
    uint32_t lo = (uint32_t)x, hi = (uint32_t)(x >> 32), lo2 = lo + ((uint32_t)1 << (s - 1));
    hi += lo2 < lo ? 1u : 0u;
    return s == 32 ? hi : (hi << (32 - s)) | (lo2 >> s);
}

/* (uint32_t)((x << e) >> 32) for e < 64: the top word of x shifted left,
 * in 32-bit shifts */
FR_ALWAYS_INLINE uint32_t fr_top32(uint64_t x, unsigned e)
{
    uint32_t lo = (uint32_t)x, hi = (uint32_t)(x >> 32);
    if (e >= 32) return lo << (e - 32);
    return e == 0 ? hi : (hi << e) | (lo >> (32 - e));
}

/* leading zero bits of a non-zero 64-bit value */
FR_INLINE unsigned fr_clz64(uint64_t x)
{
    uint32_t hi = (uint32_t)(x >> 32);
    return hi ? FR_CLZ32(hi) : 32u + FR_CLZ32((uint32_t)x);
}

/* 1/sqrt(X / 2^32) in Q.30 for 2^30 <= X < 2^32, i.e. in (2^30, 2^31];
 * relative error < 2^-28 (tests/c/core_tests.c samples it; over every input
 * it is 2^-29.2). No division: a seed interpolated between 49 knots, then one
 * step of the series of 1/sqrt(1 - rho) from one 32x32 -> 64 product. */
uint32_t fr_rsqrt32(uint32_t x);

/* num / den in Q.30 for 0 <= num <= den, 0 < den < 2^64, by reciprocal:
 * |error| <= 2^-28 of 1.0. */
uint32_t fr_ratio_q30(uint64_t num, uint64_t den);

/* x * k, exact when the result fits 127 bits (two's complement wrap above). */
fr_i128 fr_i128_mul_u32(fr_i128 x, uint32_t k);

/* Exact signed product of two int64 whose magnitudes are below 2^63. */
fr_i128 fr_mul128(int64_t a, int64_t b);

/* floor(sqrt(x)) for x < 2^64, exact: an fr_rsqrt32 estimate corrected
 * by its remainder. */
uint32_t fr_isqrt64(uint64_t x);

/* sqrt of a non-negative 128-bit value (< 2^126), to about 31 significant
 * bits: exact below 2^62, relative error < 2^-30 above. */
uint64_t fr_isqrt128(fr_i128 x);

/* Q.30 of 2^32 / d for 2^31 <= d < 2^32, in (2^30, 2^31]: relative error
 * < 2^-29 (tests/c/core_tests.c). */
uint32_t fr_recip_q30(uint32_t d);

/* A direction as its unit vector's pieces: v cut to 30 bits (w, signed, the
 * largest magnitude in [2^29, 2^30)) and y with v / |v| = w y / 2^sh in Q.30.
 * Enough to take dot products with v / |v| without forming it. */
typedef struct {
    int32_t w[3];
    uint32_t y;
    unsigned sh;
} fr_dir;

/* v's direction; false (and no direction) when v is zero. |v_i| < 2^62. */
FR_WARN_UNUSED bool fr_dir3(const int64_t v[3], fr_dir *d);

/* n . (v / |v|) in Q.30 for a Q.30 vector n with |n| <= 2^30 (1 + 2^-8):
 * error < 2^-26 of 1.0. The 30-bit cut of v turns its direction by at most
 * 2 sqrt(3) 2^-29 (2^-27.2), fr_rsqrt32 scales by 2^-28, and the dot's and
 * the result's roundings add 2^-30 and 2^-31; measured below 2^-28 over
 * random vectors (tests/c/core_tests.c). */
int32_t fr_dir_dot(const fr_dir *d, const int32_t n[3]);

/* Unit vector of v in Q.30, or the zero vector when v is zero. Any scale of
 * input works; |v_i| < 2^62. Error of each component < 2^-26 of 1.0. */
void fr_unit3(const int64_t v[3], int32_t out[3]);

/* Q.30 product with rounding; |a|,|b| <= 2^31. */
FR_INLINE int32_t fr_mul_q30(int32_t a, int32_t b)
{
    return (int32_t)fr_rsr(fr_smul32(a, b), FR_UNIT_FRAC);
}

/* the same for 0 <= a, b <= 2^30 (the same integers, without the signs) */
FR_ALWAYS_INLINE uint32_t fr_umul_q30(uint32_t a, uint32_t b)
{
    return fr_round_shr32(fr_umul32(a, b), FR_UNIT_FRAC);
}

/* x^n in Q.30 for 0 <= x <= 1.0 (Q.30), n >= 1: binary exponentiation, each
 * step rounded, so the error grows at most linearly in log2(n) steps. */
int32_t fr_pow_q30(int32_t x, uint32_t n);

#endif
