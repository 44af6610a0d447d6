/* The fixed-point library's 32-bit and two-word functions (fr_fixed.h), each
 * against a wide reference (the compiler's 64- and 128-bit integers, libm's
 * sqrt), exhaustively where the domain allows and over random and edge inputs
 * where not. Built under UBSan with traps (Makefile, test-c), so an overflow
 * or a shift of a negative value is a failure too. The 64- and 128-bit
 * functions are checked in core_tests.c. */
#include <math.h>
#include <stdio.h>

#include "../../firmware/core/fr_fixed.h"

#define XORSHIFT_SEED 0x9E3779B97F4A7C15u
#include "xorshift.h"

__extension__ typedef __int128 i128;
__extension__ typedef unsigned __int128 u128;

static long failures, checks;

#define CHECK(cond, ...)                                                      \
    do {                                                                      \
        checks++;                                                             \
        if (!(cond) && failures++ < 20) {                                     \
            fprintf(stderr, "%s:%d: %s: ", __FILE__, __LINE__, #cond);        \
            fprintf(stderr, __VA_ARGS__);                                     \
            fputc('\n', stderr);                                              \
        }                                                                     \
    } while (0)

/* round(x / 2^s) to nearest, ties as asked, in 128 bits */
static i128 ref_div_pow2(i128 x, unsigned s, int ties_away)
{
    i128 d = (i128)1 << s, q, r;
    if (s == 0) return x;
    q = x >= 0 ? x / d : -((-x + d - 1) / d);   /* floor */
    r = x - q * d;                               /* 0 <= r < d */
    if (2 * r > d) q++;
    else if (2 * r == d && (!ties_away || x > 0)) q++;   /* up, or away (x > 0) */
    return q;
}

static unsigned ref_bits(uint64_t x)
{
    unsigned n = 0;
    while (x) { n++; x >>= 1; }
    return n;
}

static uint32_t edge32(unsigned k)
{
    /* 2^b - 1, 2^b, 2^b + 1 for every b, and the extremes */
    uint32_t p = (uint32_t)1 << (k / 3 % 32);
    return k / 3 >= 32 ? 0xffffffffu - (k % 3) : p + (uint32_t)(k % 3) - 1u;
}

static void test_bits_and_clz(void)
{
    uint32_t x;
    unsigned k;
    for (x = 0; x < (1u << 20); x++) {
        CHECK(fr_bits32(x) == ref_bits(x), "bits(%u)", x);
        if (x) CHECK(fr_clz32_table(x) == 32 - ref_bits(x), "clz32_table(%u)", x);
    }
    CHECK(fr_clz32_table(0) == 32, "clz32_table(0)");
    for (k = 0; k < 99; k++) {
        x = edge32(k);
        CHECK(fr_bits32(x) == ref_bits(x), "bits(%u)", x);
        if (x) CHECK(FR_CLZ32(x) == 32 - ref_bits(x) && fr_clz32_table(x) == FR_CLZ32(x), "clz(%u)", x);
    }
    for (k = 0; k < 1000000; k++) {
        uint64_t v = rnd() >> (rnd() & 63);
        x = (uint32_t)v;
        CHECK(fr_bits32(x) == ref_bits(x), "bits(%u)", x);
        if (x) CHECK(fr_clz32_table(x) == 32 - ref_bits(x), "clz32_table(%u)", x);
        if (v) CHECK(fr_clz64(v) == 64 - ref_bits(v), "clz64(%llu)", (unsigned long long)v);
    }
}

static void test_shifts(void)
{
    int32_t x;
    unsigned s, k;
    /* every x in [-2^14, 2^14] at every shift, then edges and random words */
    for (s = 0; s < 32; s++) {
        for (x = -(1 << 14); x <= (1 << 14); x++) {
            CHECK(fr_rsr32_away(x, s) == ref_div_pow2(x, s, 1), "rsr32_away(%d, %u)", x, s);
            if (s) CHECK(fr_rsr_up(x, s) == ref_div_pow2(x, s, 0), "rsr_up(%d, %u)", x, s);
            CHECK(fr_asr(x, s) == (x >= 0 ? x >> s : -((-(int64_t)x + ((int64_t)1 << s) - 1) >> s)),
                  "asr(%d, %u)", x, s);
            CHECK(fr_shr32((uint32_t)x, s) == (uint32_t)x >> s, "shr32");
            CHECK(fr_shl32((uint32_t)x, s) == (uint32_t)((uint64_t)(uint32_t)x << s), "shl32");
        }
    }
    for (k = 0; k < 2000000; k++) {
        uint64_t r = rnd();
        int32_t v = (int32_t)(uint32_t)r;
        s = (unsigned)(r >> 32) % 32;
        if (v == INT32_MIN) continue;   /* outside the domain: |x| must fit */
        CHECK(fr_rsr32_away(v, s) == ref_div_pow2(v, s, 1), "rsr32_away(%d, %u)", v, s);
        if (s && v < INT32_MAX - (1 << (s - 1)) + 1)
            CHECK(fr_rsr_up(v, s) == ref_div_pow2(v, s, 0), "rsr_up(%d, %u)", v, s);
        /* fr_shl32s in its domain, |x| 2^s < 2^31 */
        v = (int32_t)(v / ((int64_t)1 << s));
        if (v != INT32_MIN && (int64_t)(v < 0 ? -(int64_t)v : v) << s < ((int64_t)1 << 31))
            CHECK(fr_shl32s(v, s) == (int64_t)v * ((int64_t)1 << s), "shl32s(%d, %u)", v, s);
    }
}

static void test_products(void)
{
    unsigned k;
    uint32_t a, b;
    /* 16x16 products, every pair of a sparse grid across the range and its edges */
    for (a = 0; a < 65536; a += 257)
        for (b = 0; b < 65536; b += 3) {
            CHECK(FR_MUL16U(a, b) == (uint64_t)a * b, "MUL16U(%u, %u)", a, b);
            CHECK(FR_MUL16S((int16_t)a, (int16_t)b) == (int64_t)(int16_t)a * (int16_t)b, "MUL16S");
        }
    for (k = 0; k < 300000; k++) {
        uint64_t r = rnd(), want;
        uint32_t hi, lo, got;
        unsigned s;
        int32_t sa, sb;
        a = k < 99 ? edge32(k) : (uint32_t)r;
        b = k < 99 ? edge32(98 - k) : (uint32_t)(r >> 32);
        fr_umul32_w2(a, b, &hi, &lo);
        want = (uint64_t)a * b;
        CHECK(hi == (uint32_t)(want >> 32) && lo == (uint32_t)want, "umul32_w2(%u, %u)", a, b);
        CHECK(fr_umul32(a, b) == want, "umul32(%u, %u)", a, b);
        /* two-word shift: every s whose result fits 32 bits */
        for (s = 0; s < 64; s++) {
            u128 q = ((u128)want + (s ? (u128)1 << (s - 1) : 0)) >> s;
            /* the domain: a result that fits, and x + 2^(s-1) below 2^64 */
            if (q >> 32 || (s && want > ~(uint64_t)0 - ((uint64_t)1 << (s - 1)))) continue;
            got = fr_w2_rsr_up(hi, lo, s);
            CHECK(got == (uint32_t)q, "w2_rsr_up(%llu, %u)", (unsigned long long)want, s);
            if (s >= 1 && s <= 32 && (want >> 63) == 0)
                CHECK(fr_u64_rsr_up(want, s) == (uint32_t)q, "u64_rsr_up(%llu, %u)",
                      (unsigned long long)want, s);
        }
        /* the signed rounded product, where the result fits int32 */
        sa = (int32_t)a >> (r & 15);
        sb = (int32_t)b >> ((r >> 8) & 15);
        if (sa == INT32_MIN || sb == INT32_MIN) continue;
        for (s = 1; s < 63; s += 1 + (unsigned)(r >> 60)) {
            i128 q = ref_div_pow2((i128)sa * sb, s, 1);
            if (q > INT32_MAX || q < -INT32_MAX) continue;
            CHECK(fr_mul32_rsr_away(sa, sb, s) == q, "mul32_rsr_away(%d, %d, %u)", sa, sb, s);
        }
    }
}

static void test_w2(void)
{
    unsigned k;
    for (k = 0; k < 2000000; k++) {
        uint64_t x = rnd() >> 1, y = rnd() >> 1;
        int32_t v = (int32_t)(uint32_t)rnd();
        fr_w2 a, b, s, q;
        if (v == INT32_MIN) continue;
        a.hi = (uint32_t)(x >> 32); a.lo = (uint32_t)x;
        b.hi = (uint32_t)(y >> 32); b.lo = (uint32_t)y;
        s = fr_w2_add(a, b);
        CHECK(((uint64_t)s.hi << 32 | s.lo) == x + y, "w2_add");
        CHECK(fr_w2_ge(a, b) == (x >= y) && fr_w2_ge(a, a), "w2_ge");
        q = fr_w2_sq(v);
        CHECK(((uint64_t)q.hi << 32 | q.lo) == (uint64_t)((int64_t)v * v), "w2_sq(%d)", v);
    }
}

static void test_roots(void)
{
    uint32_t g, x;
    double worst_r = 0, worst_s = 0;
    /* fr_rsqrt_p15 depends on x >> 16 alone: every such input, at both ends of
     * each block of 2^16 (the reference moves within it) */
    for (g = 1u << 14; g < 1u << 16; g++) {
        unsigned e;
        for (e = 0; e < 2; e++) {
            uint32_t in = (g << 16) | (e ? 0xffffu : 0u);
            double want = 32768.0 / sqrt(in / 4294967296.0), err;
            uint32_t got = fr_rsqrt_p15(in);
            err = fabs(got - want) / want;
            if (err > worst_r) worst_r = err;
            CHECK(err < pow(2, -14), "rsqrt_p15(%u) = %u, want %.3f", in, got, want);
            CHECK(got >= 32767u && got < 65536u, "rsqrt_p15(%u) = %u out of [2^15 - 1, 2^16)",
                  in, got);
        }
    }
    /* fr_sqrt_p15: every input below 2^24, then random words; an integer, so
     * within a unit of the root as well as the relative bound */
    for (x = 0; x < (1u << 24) + 4000000u; x++) {
        uint32_t in = x < (1u << 24) ? x : (uint32_t)rnd();
        double want = sqrt((double)in), err;
        uint32_t got = fr_sqrt_p15(in);
        CHECK(fabs(got - want) < 1.0 + want * pow(2, -13), "sqrt_p15(%u) = %u, want %.3f", in,
              got, want);
        if (in < (1u << 30)) continue;
        err = fabs(got - want) / want;          /* the unit is below 2^-15 of the root */
        if (err > worst_s) worst_s = err;
    }
    printf("rsqrt_p15 worst relative error 2^%.2f, sqrt_p15 (x >= 2^30) 2^%.2f\n", log2(worst_r), log2(worst_s));
}

int main(void)
{
    test_bits_and_clz();
    test_shifts();
    test_products();
    test_w2();
    test_roots();
    printf("%ld passed, %ld failed\n", checks - failures, failures);
    return failures != 0;
}
