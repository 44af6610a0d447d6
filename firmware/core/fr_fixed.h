/* fr_fixed.h - the core's fixed-point library, which both fixed-point
 * kernels (fx64, fx32) are written in: shifts, products and sums of 32-bit
 * words and of two words (fr_w2), 64-bit and exact 128-bit arithmetic
 * (fr_i128), clz, square roots and reciprocal square roots, and the Q.30
 * unit vectors, dot products and powers of fx64; and every number format of
 * the wire and of fx64. tests/c/arith_tests.c checks each function against a
 * wide reference under UBSan (core_tests.c the 64- and 128-bit ones).
 *
 * Names say how a function rounds: asr floors (an arithmetic shift right),
 * rsr rounds to nearest with the tie rule after it (_up: ties toward +inf,
 * _away: ties away from zero); p15 is a result to about 15 bits. A 32 is a
 * 32-bit operand or result where a 64-bit twin exists.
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

/* The wide helpers marked FR_AVR_ONCE(spec) are spec (in line) everywhere
 * but on the AVR, where each is a C99 inline definition with its one
 * external definition in fr_fixed.c: avr-gcc -fno-inline would otherwise
 * put a static copy in every file that calls it, flash the Uno lacks. */
#if defined(__AVR__)
#define FR_AVR_ONCE(spec) inline
#else
#define FR_AVR_ONCE(spec) spec
#endif

#if defined(__AVR__)
/* fr_asr, fr_rsr_up and fr_shl below, on the AVR in assembly on the registers
 * (fr_fixed.c: whole bytes by moves, then single bits), where avr-gcc calls
 * its 64-bit shift loops, comparisons and negations: the same integers, s < 64 */
int64_t fr_asr(int64_t x, unsigned s);
int64_t fr_rsr_up(int64_t x, unsigned s);
int64_t fr_shl(int64_t x, unsigned s);
#else
/* Floor division by 2^s for any sign: arithmetic shift without relying on
 * implementation-defined behaviour. */
FR_INLINE int64_t fr_asr(int64_t x, unsigned s)
{
    if (x >= 0) return (int64_t)((uint64_t)x >> s);
    return -(int64_t)(((uint64_t)(-(x + 1)) >> s)) - 1;
}

/* Round-to-nearest division by 2^s (ties toward +inf), s >= 1. */
FR_INLINE int64_t fr_rsr_up(int64_t x, unsigned s)
{
    return fr_asr(x + ((int64_t)1 << (s - 1)), s);
}

/* x * 2^s, for |x| * 2^s < 2^63 (left shift of a negative value is UB). */
FR_INLINE int64_t fr_shl(int64_t x, unsigned s)
{
    return x * ((int64_t)1 << s);
}
#endif

/* --- 32-bit words: what fx32 is built from (and any core without 64-bit
 * registers). No int64 below until fr_i128. ----------------------------- */

/* 16x16 -> 32 products, for operands known to fit 16 bits: on the AVR these
 * are its hardware multiplies, where a 32x32 product is a library loop */
#if defined(__AVR__) && defined(__AVR_HAVE_MUL__)
/* avr-gcc -Os often turns these into its 32x32 routine (__mulsi3, which
 * calls two more: ~70 cycles where the 16x16 one takes ~20), so they call
 * libgcc's widening 16x16 routines by hand, with their register convention
 * (r27:r26 * r19:r18 -> r25:r22, clobbering only r0 and clearing r1). The
 * products are exact either way: the images do not change. */
#define FR_AVR_MUL16(fn, T, S, a, b) __extension__({                          \
    S fr_xa_ = (S)(a), fr_xb_ = (S)(b);   /* first: they may call (r18-r27) */  \
    register S fr_ma_ __asm__("r26") = fr_xa_;                                 \
    register S fr_mb_ __asm__("r18") = fr_xb_;                                 \
    register T fr_mc_ __asm__("r22");                                          \
    __asm__("%~call " fn : "=r"(fr_mc_) : "r"(fr_ma_), "r"(fr_mb_));           \
    fr_mc_; })
#define FR_MUL16U(a, b) (__builtin_constant_p(a) && __builtin_constant_p(b)                  \
    ? (uint32_t)(uint16_t)(a) * (uint16_t)(b)                                               \
    : FR_AVR_MUL16("__umulhisi3", uint32_t, uint16_t, (a), (b)))
/* signed: libgcc's __mulhisi3 is the unsigned product and two corrections
 * (~35 cycles); fr_avr_mulhisi3 (fr_fixed.c) forms it with MULS and MULSU
 * (~25), which take r16-r23 only: a in r21:r20, b in r19:r18, the product
 * in r25:r22, r26 clobbered */
#define FR_MUL16S(a, b) (__builtin_constant_p(a) && __builtin_constant_p(b)                  \
    ? (int32_t)(int16_t)(a) * (int16_t)(b)                                                  \
    : __extension__({                                                                       \
        int16_t fr_sa_ = (int16_t)(a), fr_sb_ = (int16_t)(b);                               \
        register int16_t fr_ra_ __asm__("r20") = fr_sa_;                                    \
        register int16_t fr_rb_ __asm__("r18") = fr_sb_;                                    \
        register int32_t fr_rc_ __asm__("r22");                                             \
        __asm__("%~call fr_avr_mulhisi3" : "=r"(fr_rc_) : "r"(fr_ra_), "r"(fr_rb_) : "r26"); \
        fr_rc_; }))
/* the same product in line (four MULs, 14 words), for the few helpers that
 * run most often per pixel, where the call and its register moves cost as
 * much as the product: flash allows no more (32 KB) */
#define FR_MUL16U_NOW(a, b) __extension__({                                    \
    uint16_t fr_na_ = (uint16_t)(a), fr_nb_ = (uint16_t)(b);                   \
    uint32_t fr_nc_;                                                           \
    __asm__("mul %A1, %A2\n\tmovw %A0, r0\n\tmul %B1, %B2\n\tmovw %C0, r0\n\t"   \
            "mul %A1, %B2\n\tadd %B0, r0\n\tadc %C0, r1\n\tclr r1\n\tadc %D0, r1\n\t" \
            "mul %B1, %A2\n\tadd %B0, r0\n\tadc %C0, r1\n\tclr r1\n\tadc %D0, r1"  \
            : "=&r"(fr_nc_) : "r"(fr_na_), "r"(fr_nb_));                       \
    fr_nc_; })
#else
#define FR_MUL16U(a, b) ((uint32_t)(uint16_t)(a) * (uint16_t)(b))
#define FR_MUL16S(a, b) ((int32_t)(int16_t)(a) * (int16_t)(b))
#define FR_MUL16U_NOW(a, b) FR_MUL16U(a, b)
#endif

FR_ALWAYS_INLINE int32_t fr_abs32(int32_t x) { return x < 0 ? -x : x; }

FR_ALWAYS_INLINE int32_t fr_max32(int32_t a, int32_t b) { return a > b ? a : b; }

/* number of bits of x (0 for 0), 32 - clz for x > 0, by halving steps: inline
 * and branch-light where FR_CLZ32 would be a library call (AVR, and fx32 on
 * the Cortex-M0, where its table would cost a load per call too) */
FR_ALWAYS_INLINE unsigned fr_bits32(uint32_t x)
{
    unsigned n = 0;
    if (x >= ((uint32_t)1 << 16)) { x >>= 16; n += 16; }
    if (x >= ((uint32_t)1 << 8)) { x >>= 8; n += 8; }
    if (x >= ((uint32_t)1 << 4)) { x >>= 4; n += 4; }
    if (x >= ((uint32_t)1 << 2)) { x >>= 2; n += 2; }
    if (x >= ((uint32_t)1 << 1)) { x >>= 1; n += 1; }
    return n + (unsigned)x;
}

/* x >> s and x << s for s < 32 that the compiler cannot see: on the AVR a
 * shift by a variable count is a loop of one bit per pass, so it goes by
 * 16, 8, 4, 2, 1 (byte moves and a few single shifts) */
#if defined(__AVR__)
/* one bit of a 32-bit shift, four instructions: avr-gcc -Os makes x >>= 4
 * and x >>= 2 loops (7 cycles a bit), these are unrolled (4) */
#define FR_AVR_SHR1(x) __asm__("lsr %D0\n\tror %C0\n\tror %B0\n\tror %A0" : "+r"(x))
#define FR_AVR_SHL1(x) __asm__("lsl %A0\n\trol %B0\n\trol %C0\n\trol %D0" : "+r"(x))

/* in assembly (fr_fixed.c), one copy in flash: x in r25:r22, s in r20; whole
 * bytes by moves, then at most 7 single bits */
uint32_t fr_shr32_v(uint32_t x, unsigned s);
uint32_t fr_shl32_v(uint32_t x, unsigned s);
/* |x| >> s with x's sign (truncation toward zero), s < 32: fr_shr32_v between
 * two negations */
int32_t fr_avr_cut32(int32_t x, unsigned s);

#define FR_AVR_SHR1_16(x) __asm__("lsr %B0\n\tror %A0" : "+r"(x))

/* a count the compiler knows: whole bytes first (register moves), then the
 * rest bit by bit, unrolled on as few bytes as remain (avr-gcc loops at 7
 * cycles a bit, at -O2 too); 5 to 7 bits after at least one whole byte go
 * as 3 to 1 bits left and one byte more right, in the byte freed. The
 * branches fold: s is a constant. */
FR_ALWAYS_INLINE uint32_t fr_shr32_c(uint32_t x, unsigned s)
{
    unsigned r = s & 7u;
    if (s >= 24) return (uint8_t)(x >> 24) >> r;
    if (s >= 16) {
        uint16_t h = (uint16_t)(x >> 16);
        if (r >= 5) {   /* x >> 8 has 8 free bits: (x >> 8) << (8 - r) >> 16 */
            uint32_t y = x >> 8;
            FR_AVR_SHL1(y);
            if (r <= 6) FR_AVR_SHL1(y);
            if (r <= 5) FR_AVR_SHL1(y);
            return (uint16_t)(y >> 16);
        }
        if (r >= 1) FR_AVR_SHR1_16(h);
        if (r >= 2) FR_AVR_SHR1_16(h);
        if (r >= 3) FR_AVR_SHR1_16(h);
        if (r >= 4) FR_AVR_SHR1_16(h);
        return h;
    }
    if (s >= 8) {
        uint32_t y = x >> 8;
        if (r >= 5) {
            FR_AVR_SHL1(y);
            if (r <= 6) FR_AVR_SHL1(y);
            if (r <= 5) FR_AVR_SHL1(y);
            return y >> 8;
        }
        x = y;
    }
    if (r >= 1) FR_AVR_SHR1(x);
    if (r >= 2) FR_AVR_SHR1(x);
    if (r >= 3) FR_AVR_SHR1(x);
    if (r >= 4) FR_AVR_SHR1(x);
    if (r >= 5) FR_AVR_SHR1(x);
    if (r >= 6) FR_AVR_SHR1(x);
    if (r >= 7) FR_AVR_SHR1(x);
    return x;
}

#define fr_shr32(x, s) (__builtin_constant_p(s) ? fr_shr32_c((x), (s)) : fr_shr32_v((x), (s)))
#define fr_shl32(x, s) fr_shl32_v((x), (s))
#else
FR_ALWAYS_INLINE uint32_t fr_shr32(uint32_t x, unsigned s) { return x >> s; }
FR_ALWAYS_INLINE uint32_t fr_shl32(uint32_t x, unsigned s) { return x << s; }
#endif

/* x / 2^s rounded to nearest, ties away from zero (fr_rsr_up: ties up), any
 * sign, without shifting a negative value: one shift of the magnitude */
FR_ALWAYS_INLINE int32_t fr_rsr32_away(int32_t x, unsigned s)
{
    if (s == 0) return x;
    if (x >= 0) return (int32_t)((fr_shr32((uint32_t)x, s - 1) + 1u) >> 1);
    return -(int32_t)((fr_shr32((uint32_t)0 - (uint32_t)x, s - 1) + 1u) >> 1);
}

/* x * 2^s for any sign (the caller keeps |x| 2^s < 2^31) */
FR_ALWAYS_INLINE int32_t fr_shl32s(int32_t x, unsigned s)
{
    return x < 0 ? -(int32_t)fr_shl32((uint32_t)-x, s) : (int32_t)fr_shl32((uint32_t)x, s);
}

/* a * b as two words, from four 16x16 products (fr_umul32 is the same
 * product as one uint64: this is for code that keeps to 32-bit registers) */
FR_INLINE void fr_umul32_w2(uint32_t a, uint32_t b, uint32_t *hi, uint32_t *lo)
{
    uint32_t al = a & 0xFFFFu, ah = a >> 16, bl = b & 0xFFFFu, bh = b >> 16;
    uint32_t ll = FR_MUL16U(al, bl), lh = FR_MUL16U(al, bh), hl = FR_MUL16U(ah, bl),
             hh = FR_MUL16U(ah, bh);
    uint32_t mid = lh + hl, l;
    hh += mid < lh ? ((uint32_t)1 << 16) : 0u;
    l = ll + (mid << 16);
    hh += (mid >> 16) + (l < ll ? 1u : 0u);
    *hi = hh;
    *lo = l;
}

/* (hi, lo) / 2^s rounded to nearest, ties up, 0 <= s < 64, for
 * (hi, lo) + 2^(s-1) < 2^64 and a result that fits 32 bits */
FR_INLINE uint32_t fr_w2_rsr_up(uint32_t hi, uint32_t lo, unsigned s)
{
    if (s == 0) return lo;
    if (s <= 32) {
        uint32_t add = fr_shl32(1u, s - 1), l = lo + add;
        if (l < lo) hi++;
        return s == 32 ? hi : fr_shr32(l, s) | fr_shl32(hi, 32 - s);
    }
    hi += fr_shl32(1u, s - 33);
    return fr_shr32(hi, s - 32);
}

/* a * b / 2^s rounded to nearest, ties away from zero (the magnitude is
 * rounded), s >= 1; the caller keeps the result within int32 */
FR_INLINE int32_t fr_mul32_rsr_away(int32_t a, int32_t b, unsigned s)
{
    uint32_t ua = a < 0 ? (uint32_t)0 - (uint32_t)a : (uint32_t)a;
    uint32_t ub = b < 0 ? (uint32_t)0 - (uint32_t)b : (uint32_t)b;
    uint32_t hi, lo, r;
    fr_umul32_w2(ua, ub, &hi, &lo);
    r = fr_w2_rsr_up(hi, lo, s);
    return (a < 0) != (b < 0) ? -(int32_t)r : (int32_t)r;
}

/* 2^15 / sqrt(x / 2^32) for x in [2^30, 2^32), relative error < 2^-14
 * (tests/c/arith_tests.c, every input: the result depends on x >> 16 alone),
 * in [2^15 - 1, 2^16): a quadratic
 * seed on each quarter of [1/4, 1) (0.11% at worst) and one Newton step. The
 * coefficients are Q.14; those above 2^16 are split so every product is
 * 16x16 (no table: on the AVR one would sit in RAM). */
FR_INLINE uint32_t fr_rsqrt_p15(uint32_t x)
{
    uint32_t g = x >> 16, g2 = FR_MUL16U_NOW(g, g) >> 16, y, h, t;
    if (g < 24576u)                      /* [1/4, 3/8) */
        y = 55362u - g - (FR_MUL16U_NOW(53592u, g) >> 16) + g2 + (FR_MUL16U_NOW(48893u, g2) >> 16);
    else if (g < 32768u)                 /* [3/8, 1/2) */
        y = 46619u - g - (FR_MUL16U_NOW(5814u, g) >> 16) + (FR_MUL16U_NOW(48940u, g2) >> 16);
    else if (g < 49152u)                 /* [1/2, 3/4) */
        y = 39147u - (FR_MUL16U_NOW(42118u, g) >> 16) + (FR_MUL16U_NOW(20228u, g2) >> 16);
    else                                 /* [3/4, 1) */
        y = 32964u - (FR_MUL16U_NOW(25226u, g) >> 16) + (FR_MUL16U_NOW(8651u, g2) >> 16);
    y <<= 1;                                               /* Q.15 */
    if (y > 65535u) y = 65535u;
    h = FR_MUL16U_NOW(g, (FR_MUL16U_NOW(y, y) + 32768u) >> 16);        /* g y^2, Q.30 */
    t = (uint32_t)3221225472u - h;                         /* 3 - g y^2, Q.30 */
    return fr_shr32(FR_MUL16U_NOW(y, (t + 32768u) >> 16), 15);
}

/* sqrt(x) within one unit plus 2^-13 of it (tests/c/arith_tests.c: every
 * x < 2^24 and random words, worst 2^-13.5 from the seed's truncations);
 * fr_isqrt64 is the exact floor, for cores with 64-bit products */
FR_INLINE uint32_t fr_sqrt_p15(uint32_t x)
{
    unsigned sh, h;
    uint32_t xn, r;
    if (x == 0) return 0;
    sh = (32u - fr_bits32(x)) & ~1u;
    xn = fr_shl32(x, sh);                           /* [2^30, 2^32) */
    r = fr_shr32(FR_MUL16U(xn >> 16, fr_rsqrt_p15(xn)), 15);   /* sqrt(xn), [2^15, 2^16] */
    h = sh / 2;
    return h ? (fr_shr32(r, h - 1) + 1u) >> 1 : r;
}

/* --- two-word arithmetic: r = a + b for any struct of unsigned words lo, hi
 * (fr_i128, fr_w2), the carry from the low word */
#define FR_ADD_WORDS(r, a, b) \
    ((r).lo = (a).lo + (b).lo, (r).hi = (a).hi + (b).hi + ((r).lo < (a).lo ? 1u : 0u))

/* A signed 128-bit integer, two's complement in two 64-bit halves. C99 has
 * no portable __int128, and the discriminant of the exact intersection test
 * needs ~103 bits. */
typedef struct {
    uint64_t lo;
    uint64_t hi;
} fr_i128;

#if defined(__AVR__)
/* On the AVR these are byte loops in assembly on the values in memory
 * (fr_fixed.c): avr-gcc's 64-bit adds are library calls whose register
 * saves deepened fk_disc's chain past the stack the Uno has (README's Uno
 * block measures it). */
fr_i128 fr_i128_add(fr_i128 a, fr_i128 b);
fr_i128 fr_i128_neg(fr_i128 a);
fr_i128 fr_i128_sub(fr_i128 a, fr_i128 b);
#else
FR_INLINE fr_i128 fr_i128_add(fr_i128 a, fr_i128 b)
{
    fr_i128 r;
    FR_ADD_WORDS(r, a, b);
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

#endif

/* a + b as int64, for two int32, in 32-bit words: GCC's Thumb-1 code for a
 * widening 64-bit sum spills its four words to the stack and back */
FR_ALWAYS_INLINE int64_t fr_add32_wide(int32_t a, int32_t b)
{
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
    /* the same words in Thumb-1: the signs by ASRS, the carry by ADCS (4
     * instructions where GCC's compares took about twice as many) */
    uint32_t lo = (uint32_t)a, hi, t;
    uint64_t u;
    __asm__(".syntax unified\n\t"
            "asrs %[hi], %[lo], #31\n\t"
            "asrs %[t], %[b], #31\n\t"
            "adds %[lo], %[lo], %[b]\n\t"
            "adcs %[hi], %[hi], %[t]\n\t"
            ".syntax divided"
            : [lo] "+l"(lo), [hi] "=&l"(hi), [t] "=&l"(t)
            : [b] "l"(b)
            : "cc");
    u = ((uint64_t)hi << 32) | lo;
#else
    uint32_t lo = (uint32_t)a + (uint32_t)b;
    uint32_t hi = (a < 0 ? ~(uint32_t)0 : 0u) + (b < 0 ? ~(uint32_t)0 : 0u) + (lo < (uint32_t)a ? 1u : 0u);
    uint64_t u = ((uint64_t)hi << 32) | lo;
#endif
    return u >> 63 ? -(int64_t)~u - 1 : (int64_t)u;   /* the pattern, without an implementation-defined conversion */
}

/* a - b for an int32 a and an int64 b (the difference fits), in 32-bit words
 * for the same reason */
FR_ALWAYS_INLINE int64_t fr_sub_wide(int32_t a, int64_t b)
{
    uint64_t ub = (uint64_t)b;
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
    /* the same words in Thumb-1: a's sign by ASRS, the borrow by SBCS */
    uint32_t lo = (uint32_t)a, hi, bl = (uint32_t)ub, bh = (uint32_t)(ub >> 32);
    uint64_t u;
    __asm__(".syntax unified\n\t"
            "asrs %[hi], %[lo], #31\n\t"
            "subs %[lo], %[lo], %[bl]\n\t"
            "sbcs %[hi], %[hi], %[bh]\n\t"
            ".syntax divided"
            : [lo] "+l"(lo), [hi] "=&l"(hi)
            : [bl] "l"(bl), [bh] "l"(bh)
            : "cc");
    u = ((uint64_t)hi << 32) | lo;
#else
    uint32_t bl = (uint32_t)ub, lo = (uint32_t)a - bl;
    uint32_t hi = (a < 0 ? ~(uint32_t)0 : 0u) - (uint32_t)(ub >> 32) - ((uint32_t)a < bl ? 1u : 0u);
    uint64_t u = ((uint64_t)hi << 32) | lo;
#endif
    return u >> 63 ? -(int64_t)~u - 1 : (int64_t)u;
}

#if defined(__AVR__)
/* x < 0 for an int64 in memory, by its top byte (little-endian): avr-gcc
 * compares by a library call (__cmpdi2_s8) */
#define FR_NEG64_AT(p) ((((const unsigned char *)(p))[7] & 0x80u) != 0)
#else
#define FR_NEG64_AT(p) (*(p) < 0)
#endif

#if defined(__AVR__)
/* the top byte's sign (little-endian): a shift by 63 is a library loop there */
FR_INLINE bool fr_i128_neg_p(fr_i128 a) { return (((const unsigned char *)&a.hi)[7] & 0x80u) != 0; }
#else
FR_INLINE bool fr_i128_neg_p(fr_i128 a) { return (a.hi >> 63) != 0; }
#endif

FR_INLINE fr_i128 fr_i128_from(int64_t x)
{
    fr_i128 r;
    r.lo = (uint64_t)x;
    r.hi = x < 0 ? ~(uint64_t)0 : 0u;
    return r;
}

/* An unsigned two-word value, fr_i128's shape at half the width, for code
 * that keeps to 32-bit registers: sums and squares of 32-bit magnitudes. */
typedef struct { uint32_t hi, lo; } fr_w2;

FR_ALWAYS_INLINE fr_w2 fr_w2_add(fr_w2 a, fr_w2 b)
{
    fr_w2 r;
    FR_ADD_WORDS(r, a, b);
    return r;
}

/* x^2, exact */
FR_ALWAYS_INLINE fr_w2 fr_w2_sq(int32_t x)
{
    fr_w2 r;
    uint32_t m = (uint32_t)fr_abs32(x);
    fr_umul32_w2(m, m, &r.hi, &r.lo);
    return r;
}

/* a >= b */
FR_ALWAYS_INLINE bool fr_w2_ge(fr_w2 a, fr_w2 b) { return a.hi > b.hi || (a.hi == b.hi && a.lo >= b.lo); }

/* Exact 32x32 -> 64 products (FR_SLOW_WIDE_MUL in fr_util.h says why they
 * are not always a plain cast). */
#if defined(__AVR__) && defined(__AVR_HAVE_MUL__)
/* The AVR's: sixteen MULs by columns in fr_avr_umul32 (fr_fixed.c), one
 * copy in flash, where the C below costs four 32-bit library products and
 * 64-bit shifts per call (several times the cycles; tools/uno_profile.py
 * measures them) and a copy in every file. The signed one corrects the high word as the C does. Exact:
 * the images do not change. */
uint64_t fr_avr_umul32(uint32_t a, uint32_t b);
int64_t fr_avr_smul32(int32_t a, int32_t b);
#define fr_umul32(a, b) fr_avr_umul32((a), (b))
#define fr_smul32(a, b) fr_avr_smul32((a), (b))
#elif FR_SLOW_WIDE_MUL
/* the C form below (any core without the widening multiply) */
FR_FAST_INLINE uint64_t fr_umul32_c(uint32_t a, uint32_t b)
{
    uint32_t a0 = a & 0xffffu, a1 = a >> 16, b0 = b & 0xffffu, b1 = b >> 16;
    /* the high word from the three upper partial products and the carries
     * of the middle column; the low word is the plain 32-bit product */
    uint32_t mid = a0 * b1 + ((a0 * b0) >> 16);     /* < 2^32 */
    uint32_t mid2 = a1 * b0 + (mid & 0xffffu);      /* < 2^32 */
    uint32_t hi = a1 * b1 + (mid >> 16) + (mid2 >> 16);
    return ((uint64_t)hi << 32) | (uint32_t)(a * b);
}

#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
/* The same product in Thumb-1 assembly: four MULS of 16-bit halves, the
 * middle column's carry (rare) by a branch, then one ADDS/ADCS pair; 15
 * instructions where GCC makes about 21 of the C (it cannot use the carry
 * flag). Constants keep the C, which folds. tests/c/thumb1_tests.c compares
 * the two under QEMU. */
FR_ALWAYS_INLINE uint64_t fr_umul32_asm(uint32_t a, uint32_t b)
{
    uint32_t lo = a, bl = b, hi, mid, t;
    __asm__(".syntax unified\n\t"
            "lsrs %[hi], %[lo], #16\n\t"     /* a1 */
            "lsrs %[t], %[bl], #16\n\t"      /* b1 */
            "uxth %[lo], %[lo]\n\t"          /* a0 */
            "uxth %[bl], %[bl]\n\t"          /* b0 */
            "movs %[mid], %[lo]\n\t"
            "muls %[mid], %[t]\n\t"          /* a0 b1 */
            "muls %[t], %[hi]\n\t"           /* a1 b1 */
            "muls %[hi], %[bl]\n\t"          /* a1 b0 */
            "muls %[lo], %[bl]\n\t"          /* a0 b0 */
            "adds %[mid], %[mid], %[hi]\n\t" /* the middle column, its carry 2^48 */
            "bcc 1f\n\t"
            "movs %[bl], #1\n\t"
            "lsls %[bl], %[bl], #16\n\t"
            "adds %[t], %[t], %[bl]\n"
            "1:\n\t"
            "lsls %[hi], %[mid], #16\n\t"
            "lsrs %[mid], %[mid], #16\n\t"
            "adds %[lo], %[lo], %[hi]\n\t"
            "adcs %[t], %[t], %[mid]\n\t"
            ".syntax divided"
            : [lo] "+l"(lo), [bl] "+l"(bl), [hi] "=&l"(hi), [mid] "=&l"(mid), [t] "=&l"(t)
            :
            : "cc");
    return ((uint64_t)t << 32) | lo;
}
/* a constant operand folds in the C form; the assembly is for the rest */
#define FR_C_IF_CONST(f, a, b) (__builtin_constant_p(a) || __builtin_constant_p(b) \
    ? f##_c((a), (b)) : f##_asm((a), (b)))
#define fr_umul32(a, b) FR_C_IF_CONST(fr_umul32, a, b)
#else
#define fr_umul32(a, b) fr_umul32_c((a), (b))
#endif

/* In two's complement a = ua - 2^32 [a < 0], so modulo 2^64
 * a b = ua ub - 2^32 (ub [a < 0] + ua [b < 0]): the unsigned product of the
 * bit patterns with its high word corrected, no magnitudes and no negation. */
FR_FAST_INLINE int64_t fr_smul32_c(int32_t a, int32_t b)
{
    uint32_t ua = (uint32_t)a, ub = (uint32_t)b;
    uint64_t p = fr_umul32(ua, ub);
    uint32_t hi = (uint32_t)(p >> 32) - (a < 0 ? ub : 0u) - (b < 0 ? ua : 0u);
    uint64_t u = ((uint64_t)hi << 32) | (uint32_t)p;
    /* the pattern as int64 without an implementation-defined conversion */
    return u >> 63 ? -(int64_t)~u - 1 : (int64_t)u;
}

#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
/* The signed product in Thumb-1 assembly from signed high halves and
 * unsigned low ones: each of the four MULS fits 32 bits as it is (a1 b0 and
 * a0 b1 in (-2^31, 2^31)), the two middle terms go in sign-extended as one
 * sum (a slower path where that sum overflows a word), fewer instructions
 * than fr_umul32_asm and the two corrections above.
 * tests/c/thumb1_tests.c compares it with the compiler's 64-bit product. */
FR_ALWAYS_INLINE int64_t fr_smul32_asm(int32_t a, int32_t b)
{
    uint32_t lo = (uint32_t)a, bl = (uint32_t)b, hi, mid, t;
    uint64_t u;
    __asm__(".syntax unified\n\t"
            "asrs %[hi], %[lo], #16\n\t"     /* a1, signed */
            "asrs %[t], %[bl], #16\n\t"      /* b1, signed */
            "uxth %[lo], %[lo]\n\t"          /* a0 */
            "uxth %[bl], %[bl]\n\t"          /* b0 */
            "movs %[mid], %[lo]\n\t"
            "muls %[mid], %[t]\n\t"          /* a0 b1 */
            "muls %[t], %[hi]\n\t"           /* a1 b1 */
            "muls %[hi], %[bl]\n\t"          /* a1 b0 */
            "muls %[lo], %[bl]\n\t"          /* a0 b0, unsigned */
            /* the middle terms summed in one word: |sum| < 2^32, so where it
             * overflows (V) it is the pattern and 2^32 of the sign the pattern
             * lacks, 2^16 in the high word */
            "adds %[mid], %[mid], %[hi]\n\t"
            "bvc 1f\n\t"
            "movs %[bl], #1\n\t"
            "lsls %[bl], %[bl], #16\n\t"
            "cmp %[mid], #0\n\t"
            "blt 2f\n\t"
            "negs %[bl], %[bl]\n"
            "2:\n\t"
            "adds %[t], %[t], %[bl]\n"
            "1:\n\t"
            "lsls %[bl], %[mid], #16\n\t"
            "asrs %[mid], %[mid], #16\n\t"
            "adds %[lo], %[lo], %[bl]\n\t"
            "adcs %[t], %[t], %[mid]\n\t"
            ".syntax divided"
            : [lo] "+l"(lo), [bl] "+l"(bl), [hi] "=&l"(hi), [mid] "=&l"(mid), [t] "=&l"(t)
            :
            : "cc");
    u = ((uint64_t)t << 32) | lo;
    return u >> 63 ? -(int64_t)~u - 1 : (int64_t)u;   /* the pattern, as fr_smul32_c */
}
/* w^2 where w's high half h is at most 2^15 (w < 2^31 + 2^16: fr_dir3's,
 * fr_pow_q30's and fr_isqrt128's squares): the two cross products are one,
 * 2 h l < 2^32, so three MULS and no middle carry */
FR_ALWAYS_INLINE uint64_t fr_usq30_asm(uint32_t w)
{
    uint32_t lo = w, h, t;
    __asm__(".syntax unified\n\t"
            "lsrs %[h], %[lo], #16\n\t"
            "uxth %[lo], %[lo]\n\t"
            "movs %[t], %[lo]\n\t"
            "muls %[t], %[h]\n\t"
            "lsls %[t], %[t], #1\n\t"       /* 2 h l */
            "muls %[lo], %[lo]\n\t"
            "muls %[h], %[h]\n\t"
            "lsls %[w], %[t], #16\n\t"
            "lsrs %[t], %[t], #16\n\t"
            "adds %[lo], %[lo], %[w]\n\t"
            "adcs %[h], %[h], %[t]\n\t"
            ".syntax divided"
            : [lo] "+l"(lo), [h] "=&l"(h), [t] "=&l"(t), [w] "+l"(w)
            :
            : "cc");
    return ((uint64_t)h << 32) | lo;
}
#define fr_smul32(a, b) FR_C_IF_CONST(fr_smul32, a, b)
#else
#define fr_smul32(a, b) fr_smul32_c((a), (b))
#endif
#else
FR_INLINE uint64_t fr_umul32(uint32_t a, uint32_t b) { return (uint64_t)a * b; }
FR_INLINE int64_t fr_smul32(int32_t a, int32_t b) { return (int64_t)a * b; }
#endif

#if defined(__AVR__)
/* fr_u64_rsr_up and fr_top32 below in assembly on the registers (fr_fixed.c):
 * on the AVR a 64-bit shift is a library loop, a byte is a register move.
 * The same integers. */
uint32_t fr_u64_rsr_up(uint64_t x, unsigned s);
uint32_t fr_top32(uint64_t x, unsigned e);
/* (uint32_t)(x >> s) for s <= 32 by fr_top32's one copy, where avr-gcc -Os
 * calls its 64-bit shift (and a union in line spills the value to the stack) */
#define fr_u64_bits(x, s) fr_top32((x), 32u - (s))
#else
FR_ALWAYS_INLINE uint32_t fr_u64_bits(uint64_t x, unsigned s) { return (uint32_t)(x >> s); }

/* (x + 2^(s-1)) >> s for 1 <= s <= 32 and a result below 2^32, in 32-bit
 * shifts: a 64-bit shift by a variable amount is a libgcc call on the M0. */
FR_FAST_INLINE uint32_t fr_u64_rsr_up(uint64_t x, unsigned s)
{
    uint32_t lo = (uint32_t)x, hi = (uint32_t)(x >> 32), lo2;
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
    if (!__builtin_constant_p(s)) {
        /* Thumb-1, for a count known at run time only: (x >> s) + bit s-1 of
         * x (the same word), the bit as the carry out of lo >> (s - 1) >> 1;
         * a register shift by 32 gives 0, so s = 32 needs no branch (9
         * instructions where the C's sum, compare and branch took about 15) */
        uint32_t t;
        __asm__(".syntax unified\n\t"
                "movs %[t], #32\n\t"
                "subs %[t], %[t], %[s]\n\t"
                "lsls %[hi], %[t]\n\t"
                "subs %[t], %[s], #1\n\t"
                "lsrs %[lo], %[t]\n\t"
                "lsrs %[lo], %[lo], #1\n\t"
                "orrs %[hi], %[lo]\n\t"
                "movs %[t], #0\n\t"
                "adcs %[hi], %[hi], %[t]\n\t"
                ".syntax divided"
                : [hi] "+l"(hi), [lo] "+l"(lo), [t] "=&l"(t)
                : [s] "l"(s)
                : "cc");
        return hi;
    }
#endif
    lo2 = lo + ((uint32_t)1 << (s - 1));
    hi += lo2 < lo ? 1u : 0u;
    return s == 32 ? hi : (hi << (32 - s)) | (lo2 >> s);
}

/* (uint32_t)((x << e) >> 32) for e < 64: the top word of x shifted left,
 * in 32-bit shifts */
FR_FAST_INLINE uint32_t fr_top32(uint64_t x, unsigned e)
{
    uint32_t lo = (uint32_t)x, hi = (uint32_t)(x >> 32);
    if (e >= 32) return lo << (e - 32);
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
    if (!__builtin_constant_p(e)) {
        /* Thumb-1: lo >> 32 is 0 there, so e = 0 needs no branch */
        uint32_t t;
        __asm__(".syntax unified\n\t"
                "movs %[t], #32\n\t"
                "subs %[t], %[t], %[e]\n\t"
                "lsrs %[lo], %[t]\n\t"
                "lsls %[hi], %[e]\n\t"
                "orrs %[hi], %[lo]\n\t"
                ".syntax divided"
                : [hi] "+l"(hi), [lo] "+l"(lo), [t] "=&l"(t)
                : [e] "l"(e)
                : "cc");
        return hi;
    }
#endif
    return e == 0 ? hi : (hi << e) | (lo >> (32 - e));
}

#endif
#define fr_hi32(x) fr_u64_bits((x), 32)

/* leading zero bits of a non-zero 64-bit value */
#if defined(__AVR__)
unsigned fr_clz64(uint64_t x);   /* by bytes in assembly (fr_fixed.c) */
#else
FR_ALWAYS_INLINE unsigned fr_clz64(uint64_t x)
{
    uint32_t hi = (uint32_t)(x >> 32);
    return hi ? FR_CLZ32(hi) : 32u + FR_CLZ32((uint32_t)x);
}
#endif

/* 1/sqrt(X / 2^32) in Q.30 for 2^30 <= X < 2^32, i.e. in (2^30, 2^31];
 * relative error < 2^-28 (tests/c/core_tests.c samples it; over every input
 * it is 2^-29.2). No division: a seed interpolated between 49 knots, then one
 * step of the series of 1/sqrt(1 - rho) from one 32x32 -> 64 product. */
uint32_t fr_rsqrt32(uint32_t x);
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
uint32_t fr_rsqrt32_c(uint32_t x);   /* the C form of fr_rsqrt32's Thumb-1 assembly */
#endif

/* num / den in Q.30 for 0 <= num <= den, 0 < den < 2^64, by reciprocal:
 * |error| <= 2^-28 of 1.0. */
uint32_t fr_ratio_q30(uint64_t num, uint64_t den);

/* x * k, exact when the result fits 127 bits (two's complement wrap above). */
fr_i128 fr_i128_mul_u32(fr_i128 x, uint32_t k);

/* Exact signed product of two int64 whose magnitudes are below 2^63. */
fr_i128 fr_mul128(int64_t a, int64_t b);
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
fr_i128 fr_mul128_c(int64_t a, int64_t b);   /* the C form of its Thumb-1 assembly */
#endif

#if defined(__AVR__) && defined(__AVR_HAVE_MUL__)
/* *x += *y and *r += a b (magnitudes below 2^63) in place, by the byte loops
 * of fr_fixed.c: a 16-byte value passed or returned costs its copies there */
void fr_avr_add128(fr_i128 *x, const fr_i128 *y);
#define fr_i128_add_to(x, y) fr_avr_add128((x), (y))
void fr_i128_mac(fr_i128 *r, int64_t a, int64_t b);
#endif

/* b1 b2 - a c, exactly, for magnitudes below 2^63 and a difference that fits
 * (the discriminants): on the AVR one function (fr_fixed.c) working in
 * place, since each 16-byte value passed or returned costs its stack. */
#if defined(__AVR__)
fr_i128 fr_mul128_sub(int64_t b1, int64_t b2, int64_t a, int64_t c);
#else
FR_FAST_INLINE fr_i128 fr_mul128_sub(int64_t b1, int64_t b2, int64_t a, int64_t c)
{
    return fr_i128_sub(fr_mul128(b1, b2), fr_mul128(a, c));
}
#endif

/* floor(sqrt(x)) for x < 2^64, exact: an fr_rsqrt32 estimate corrected
 * by its remainder. */
uint32_t fr_isqrt64(uint64_t x);

/* sqrt of a non-negative 128-bit value (< 2^126), to about 31 significant
 * bits: exact below 2^62, relative error < 2^-30 above. */
uint64_t fr_isqrt128(fr_i128 x);
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
uint64_t fr_isqrt128_c(fr_i128 x);   /* the C form of its Thumb-1 assembly */
#endif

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
    uint8_t bits;     /* bits of v's largest magnitude (fx64's segments scale by it) */
} fr_dir;

/* v's direction; false (and no direction) when v is zero. |v_i| < 2^62. */
FR_WARN_UNUSED bool fr_dir3(const int64_t v[3], fr_dir *d);
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
/* its C form, which its Thumb-1 assembly calls where a v_i does not fit 32 bits */
FR_WARN_UNUSED bool fr_dir3_wide(const int64_t v[3], fr_dir *d);
#endif

/* n . (v / |v|) in Q.30 for a Q.30 vector n with |n| <= 2^30 (1 + 2^-8):
 * error < 2^-26 of 1.0. The 30-bit cut of v turns its direction by at most
 * 2 sqrt(3) 2^-29 (2^-27.2), fr_rsqrt32 scales by 2^-28, and the dot's and
 * the result's roundings add 2^-30 and 2^-31; measured below 2^-28 over
 * random vectors (tests/c/core_tests.c). */
int32_t fr_dir_dot(const fr_dir *d, const int32_t n[3]);
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
int32_t fr_dir_dot_c(const fr_dir *d, const int32_t n[3]);   /* the C form of its Thumb-1 assembly */
/* round(a . b / 2^30), ties up, in Thumb-1 (fk_dot_q30) */
int64_t fr_dot3_q30(const int32_t a[3], const int32_t b[3]);
/* fr_dir3(v, d) ? fr_dir_dot(d, n) : 0, in one Thumb-1 frame (fk_light) */
int32_t fr_dir3_dot(const int64_t v[3], fr_dir *d, const int32_t n[3]);
#endif

/* Unit vector of v in Q.30, or the zero vector when v is zero. Any scale of
 * input works; |v_i| < 2^62. Error of each component < 2^-26 of 1.0. */
void fr_unit3(const int64_t v[3], int32_t out[3]);

/* Q.30 product with rounding; |a|,|b| <= 2^31. */
FR_INLINE int32_t fr_mul_q30(int32_t a, int32_t b)
{
    return (int32_t)fr_rsr_up(fr_smul32(a, b), FR_UNIT_FRAC);
}

/* the same for 0 <= a, b <= 2^30 (the same integers, without the signs) */
FR_FAST_INLINE uint32_t fr_umul_q30(uint32_t a, uint32_t b)
{
    return fr_u64_rsr_up(fr_umul32(a, b), FR_UNIT_FRAC);
}

/* x^n in Q.30 for 0 <= x <= 1.0 (Q.30), n >= 1: binary exponentiation, each
 * step rounded, so the error grows at most linearly in log2(n) steps. */
int32_t fr_pow_q30(int32_t x, uint32_t n);
#if defined(__ARM_ARCH_6M__) && !defined(FR_NO_ASM)
int32_t fr_pow_q30_c(int32_t x, uint32_t n);   /* the C form of its Thumb-1 assembly */
#endif

#endif
