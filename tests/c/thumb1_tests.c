/* The ARMv6-M assembly of fr_fixed.h (fr_umul32_asm, fr_smul32_asm,
 * fr_usq30_asm, fr_add32_wide, fr_sub_wide, fr_u64_rsr_up, fr_top32),
 * fr_num_fx64.h's (fk_row_step_asm), fr_fixed.c's Thumb-1
 * paths (fr_isqrt64's walk) and fr_fixed.c's Thumb-1 assembly (fr_mul128,
 * fr_rsqrt32, fr_isqrt128, fr_dir3, fr_dir_dot, fr_dir3_dot, fr_dot3_q30,
 * fr_pow_q30), run on
 * a Cortex-M0 under QEMU (tests/test_boards.py): each against the C form that
 * FR_NO_ASM and the other targets use, over edge and pseudo-random operands.
 * The host's tests never reach these paths. Bare metal (the boards' crt0.c),
 * with QEMU's semihosting for the one line of output
 * ("thumb1: CHECKS checks, FAILURES failures") and the exit. */
#include <stdint.h>

#include "../../firmware/core/fr_fixed.h"
#include "../../firmware/core/fr_num_fx64.h"
#include "on_target.h"

#if !defined(__ARM_ARCH_6M__) || defined(FR_NO_ASM)
#error "tests/c/thumb1_tests.c is the ARMv6-M assembly's test: build it for -mcpu=cortex-m0"
#endif

/* semihosting: op in r0, its argument in r1, by BKPT 0xAB */
static void semihost(uint32_t op, uintptr_t arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register uintptr_t r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
}

static void put_s(const char *s) { semihost(0x04u, (uintptr_t)s); }   /* SYS_WRITE0 */

static void put_u32(uint32_t v)
{
    char d[11];
    int n = 10;
    d[10] = 0;
    do { d[--n] = (char)('0' + v % 10u); v /= 10u; } while (v);
    put_s(d + n);
}

/* operands the compiler cannot see through, so the run-time paths are taken */
static volatile uint32_t va, vb;

static void umul_pair(uint32_t a, uint32_t b)
{
    uint64_t want, got;
    va = a;
    vb = b;
    want = fr_umul32_c(va, vb);
    got = fr_umul32_asm(va, vb);
    check(got == want);
    got = fr_umul32(va, vb);   /* the macro's run-time branch */
    check(got == want);
    /* and the exact product, from 32-bit products of halves the compiler forms */
    {
        uint32_t a0 = a & 0xffffu, a1 = a >> 16, b0 = b & 0xffffu, b1 = b >> 16;
        uint64_t ref = (uint64_t)(a0 * b0) + ((uint64_t)(a0 * b1) << 16) +
                       ((uint64_t)(a1 * b0) << 16) + ((uint64_t)(a1 * b1) << 32);
        check(got == ref);
    }
}

static volatile int32_t sa, sb;

static void smul_pair(int32_t a, int32_t b)
{
    int64_t want, got;
    sa = a;
    sb = b;
    want = (int64_t)sa * sb;   /* libgcc's 64-bit product (__aeabi_lmul) */
    got = fr_smul32_asm(sa, sb);
    check(got == want);
    check(fr_smul32_c(sa, sb) == want);
    check(fr_smul32(sa, sb) == want);
}

/* fr_add32_wide and fr_sub_wide's Thumb-1 words against libgcc's 64-bit sums
 * (b - c's high word from c as b's) */
static void wide_pair(int32_t a, int32_t b, int32_t c)
{
    int64_t w;
    sa = a;
    sb = b;
    check(fr_add32_wide(sa, sb) == (int64_t)sa + sb);
    w = (int64_t)((uint64_t)(int64_t)c << 31) + sb;   /* |w| < 2^62 */
    check(fr_sub_wide(sa, w) == sa - w);
}

/* fr_u64_rsr_up and fr_top32 with run-time counts (their Thumb-1 words)
 * against 64-bit shifts */
static volatile unsigned vs;
static volatile uint64_t vsx;

static void shift_one(uint64_t x, unsigned s)
{
    uint64_t top;
    vsx = x;
    vs = 1u + s % 32u;   /* 1..32 */
    if ((vsx >> 32) >> (vs - 1u) == 0 || vs == 32u)   /* a result below 2^32 */
        check(fr_u64_rsr_up(vsx, vs) == (uint32_t)((vsx >> 1 >> (vs - 1u)) + ((vsx >> (vs - 1u)) & 1u)));
    vs = s % 64u;        /* 0..63 */
    top = vs ? (vsx << vs) >> 32 : vsx >> 32;
    check(fr_top32(vsx, vs) == (uint32_t)top);
}

/* floor(sqrt(x)) digit by digit: the reference for fr_isqrt64's Thumb-1 walk */
static uint32_t isqrt_ref(uint64_t x)
{
    uint64_t r = 0, bit = (uint64_t)1 << 62;
    while (bit > x) bit >>= 2;
    while (bit) {
        if (x >= r + bit) {
            x -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return (uint32_t)r;
}

static volatile uint64_t vx;

static void isqrt_one(uint64_t x)
{
    vx = x;
    check(fr_isqrt64(vx) == isqrt_ref(vx));
}

/* fr_dir3's general form (fr_fixed.c, as every other target runs it), the
 * reference for its Thumb-1 word path */
static bool dir3_ref(const int64_t v[3], fr_dir *d)
{
    uint64_t m[3], top, s;
    uint32_t w[3];
    unsigned bits, e;
    int i;
    for (i = 0; i < 3; i++) m[i] = v[i] < 0 ? (uint64_t)0 - (uint64_t)v[i] : (uint64_t)v[i];
    top = m[0] > m[1] ? m[0] : m[1];
    if (m[2] > top) top = m[2];
    if (top == 0) return false;
    bits = 64u - fr_clz64(top);
    for (i = 0; i < 3; i++) w[i] = bits > 30 ? (uint32_t)(m[i] >> (bits - 30)) : (uint32_t)(m[i] << (30 - bits));
    d->bits = (uint8_t)bits;
    s = fr_umul32_c(w[0], w[0]) + fr_umul32_c(w[1], w[1]) + fr_umul32_c(w[2], w[2]);
    e = (s >> 60) == 0 ? 4u : 2u;
    d->y = fr_rsqrt32(e == 4 ? (uint32_t)(s >> 28) : (uint32_t)(s >> 30));
    d->sh = e == 4 ? 30u : 31u;
    for (i = 0; i < 3; i++) d->w[i] = v[i] < 0 ? -(int32_t)w[i] : (int32_t)w[i];
    return true;
}

static volatile int64_t vv3[3];

static void dir3_one(int64_t a, int64_t b, int64_t c)
{
    int64_t v[3];
    fr_dir got, want;
    bool ok_got, ok_want;
    vv3[0] = a;
    vv3[1] = b;
    vv3[2] = c;
    v[0] = vv3[0];
    v[1] = vv3[1];
    v[2] = vv3[2];
    ok_got = fr_dir3(v, &got);
    ok_want = dir3_ref(v, &want);
    check(ok_got == ok_want);
    if (ok_got && ok_want)
        check(got.w[0] == want.w[0] && got.w[1] == want.w[1] && got.w[2] == want.w[2] &&
              got.y == want.y && got.sh == want.sh && got.bits == want.bits);
}

static int64_t rnd_wide(void)   /* |x| < 2^62 at a random scale, either sign */
{
    uint64_t u = (((uint64_t)rnd32() << 32) | rnd32()) >> (2u + (rnd32() % 62u));
    return (rnd32() & 1u) ? -(int64_t)u : (int64_t)u;
}

/* fr_isqrt128: the root of x >> 2k (below 2^62) shifted back by k, the
 * reference from the digit-by-digit root */
static volatile uint64_t vlo, vhi;

static void isqrt128_one(uint64_t lo, uint64_t hi)
{
    fr_i128 x;
    unsigned bits, k = 0;
    uint64_t cut = lo, want;
    vlo = lo;
    vhi = hi;
    x.lo = vlo;
    x.hi = vhi;
    bits = hi ? 128u - fr_clz64(hi) : (lo ? 64u - fr_clz64(lo) : 0u);
    if (bits > 62) {
        k = (bits - 61) / 2;
        cut = 2 * k < 64 ? (lo >> (2 * k)) | (hi << (64 - 2 * k)) : hi >> (2 * k - 64);
    }
    want = (uint64_t)isqrt_ref(cut) << k;
    check(fr_isqrt128(x) == want);
    check(fr_isqrt128_c(x) == want);
}

/* fk_pixel_step's row update against the C form of the other targets */
static void row_step_one(void)
{
    fk_row st;
    fr_i128 disc, ddisc, d2;
    uint32_t top = rnd32();
    int64_t d2e;
    uint64_t u = ((uint64_t)(top >> (rnd32() & 31u)) << 24) ^ rnd32();   /* |d2e| < 2^56 */
    d2e = (rnd32() & 1u) ? -(int64_t)u : (int64_t)u;
    st.disc.lo = disc.lo = ((uint64_t)rnd32() << 32) | rnd32();
    st.disc.hi = disc.hi = ((uint64_t)rnd32() << 32) | rnd32();
    st.ddisc.lo = ddisc.lo = ((uint64_t)rnd32() << 32) | rnd32();
    st.ddisc.hi = ddisc.hi = ((uint64_t)rnd32() << 32) | rnd32();
    d2.lo = (uint64_t)d2e << 25;
    d2.hi = (uint64_t)fr_asr(d2e, 39);
    disc = fr_i128_add(disc, ddisc);
    ddisc = fr_i128_add(ddisc, d2);
    fk_row_step_asm(&st, d2e);
    check(st.disc.lo == disc.lo && st.disc.hi == disc.hi && st.ddisc.lo == ddisc.lo &&
          st.ddisc.hi == ddisc.hi);
}

/* fr_rsqrt32's Thumb-1 assembly against its C form (fr_rsqrt32_c) */
static void rsqrt_one(uint32_t x)
{
    va = x | 0x40000000u;   /* the domain [2^30, 2^32) */
    check(fr_rsqrt32(va) == fr_rsqrt32_c(va));
}

/* fr_dir_dot's assembly against its C form (fr_dir_dot_c), d from fr_dir3
 * and |n| <= 2^30 (1 + 2^-8) as the contract says */
static volatile int32_t vn[3];

static void dir_dot_one(const int64_t v[3], int32_t n0, int32_t n1, int32_t n2)
{
    fr_dir d;
    if (!fr_dir3(v, &d)) {   /* v = 0: no direction, a dot of 0 */
        fr_dir d2;
        int32_t nz[3];
        nz[0] = n0;
        nz[1] = n1;
        nz[2] = n2;
        check(fr_dir3_dot(v, &d2, nz) == 0);
        return;
    }
    vn[0] = n0;
    vn[1] = n1;
    vn[2] = n2;
    {
        int32_t n[3];
        n[0] = vn[0];
        n[1] = vn[1];
        n[2] = vn[2];
        fr_dir d2;
        int32_t got;
        check(fr_dir_dot(&d, n) == fr_dir_dot_c(&d, n));
        {   /* fk_dot_q30's Thumb-1 form against the C form of the other targets */
            int64_t s = fr_smul32_c(n[0], d.w[0]) + fr_smul32_c(n[1], d.w[1]) + fr_smul32_c(n[2], d.w[2]);
            check(fr_dot3_q30(n, d.w) == fr_rsr_up(s, FR_UNIT_FRAC));
            check(fr_dot3_q30(d.w, n) == fr_rsr_up(s, FR_UNIT_FRAC));
        }
        got = fr_dir3_dot(v, &d2, n);   /* the two in one frame: the same d and dot */
        check(got == fr_dir_dot_c(&d, n) && d2.w[0] == d.w[0] && d2.w[1] == d.w[1] &&
              d2.w[2] == d.w[2] && d2.y == d.y && d2.sh == d.sh && d2.bits == d.bits);
    }
}

/* fr_pow_q30's assembly against its C form (fr_pow_q30_c), 0 <= x <= 2^30 */
static volatile uint32_t vpn;

static void pow_one(uint32_t x, uint32_t n)
{
    sa = (int32_t)x;
    vpn = n;
    check(fr_pow_q30(sa, vpn) == fr_pow_q30_c(sa, vpn));
}

/* fr_mul128's assembly against its C form (fr_mul128_c) and against the
 * product from libgcc's 64-bit multiplies of 32-bit halves, |a|, |b| < 2^63 */
static volatile int64_t vma, vmb;

static void mul128_one(int64_t a, int64_t b)
{
    fr_i128 got, want;
    vma = a;
    vmb = b;
    got = fr_mul128(vma, vmb);
    want = fr_mul128_c(vma, vmb);
    check(got.lo == want.lo && got.hi == want.hi);
    {
        uint64_t ua = a < 0 ? (uint64_t)0 - (uint64_t)a : (uint64_t)a;
        uint64_t ub = b < 0 ? (uint64_t)0 - (uint64_t)b : (uint64_t)b;
        uint64_t a0 = (uint32_t)ua, a1 = ua >> 32, b0 = (uint32_t)ub, b1 = ub >> 32;
        uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
        uint64_t mid = (p00 >> 32) + (uint32_t)p01 + (uint32_t)p10;
        fr_i128 r;
        r.lo = (uint32_t)p00 | (mid << 32);
        r.hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
        if ((a < 0) != (b < 0)) {
            r.lo = ~r.lo + 1u;
            r.hi = ~r.hi + (r.lo == 0 ? 1u : 0u);
        }
        check(got.lo == r.lo && got.hi == r.hi);
    }
}

static const uint32_t edges[] = {
    0u, 1u, 2u, 0xffffu, 0x10000u, 0x10001u, 0x7fffffffu, 0x80000000u, 0x80000001u,
    0xfffeffffu, 0xffff0000u, 0xffff0001u, 0xfffffffeu, 0xffffffffu, 0x40000000u, 0x3fffffffu,
};

int main(void)
{
    unsigned i, j;
    for (i = 0; i < sizeof edges / sizeof edges[0]; i++)
        for (j = 0; j < sizeof edges / sizeof edges[0]; j++) umul_pair(edges[i], edges[j]);
    for (i = 0; i < 200000u; i++) {
        uint32_t a = rnd32(), b = rnd32();
        /* also narrower operands, as the kernels pass them */
        if (i & 1u) a >>= rnd32() & 31u;
        if (i & 2u) b >>= rnd32() & 31u;
        umul_pair(a, b);
        smul_pair((int32_t)a, (int32_t)b);
        va = a >> (1u + (i & 1u));   /* fr_usq30's w <= 2^31 (fr_dir3: < 2^30; fr_pow_q30: <= 2^30) */
        check(fr_usq30_asm(va) == fr_umul32_c(va, va));
        smul_pair(-(int32_t)(a >> 1), (int32_t)b);
        wide_pair((int32_t)a, (int32_t)b, (int32_t)rnd32() >> (rnd32() & 31u));
        shift_one(((uint64_t)a << 32 | b) >> (rnd32() & 63u), rnd32());
    }
    for (i = 0; i < 64u; i++)
        for (j = 0; j < sizeof edges / sizeof edges[0]; j++) {
            shift_one((uint64_t)edges[j] << 32 | edges[j ^ 3u], i);
            shift_one(edges[j], i);
        }
    for (i = 0; i < sizeof edges / sizeof edges[0]; i++)
        for (j = 0; j < sizeof edges / sizeof edges[0]; j++) {
            wide_pair((int32_t)edges[i], (int32_t)edges[j], (int32_t)edges[j ^ 5u]);
            smul_pair((int32_t)edges[i], (int32_t)edges[j]);
            smul_pair(-(int32_t)(edges[i] >> 1), (int32_t)edges[j]);
        }
    for (i = 0; i < 3u; i++) {
        va = (uint32_t)1 << (29u + i);
        check(fr_usq30_asm(va) == fr_umul32_c(va, va));
        va = va - 1u;
        check(fr_usq30_asm(va) == fr_umul32_c(va, va));
    }
    for (i = 0; i < 0x10000u; i += 0x101u) {   /* the high half at 2^15: w < 2^31 + 2^16 */
        va = 0x80000000u + i;
        check(fr_usq30_asm(va) == fr_umul32_c(va, va));
    }
    for (i = 16; i < 64u; i++)   /* each knot's ends, either side */
        for (j = 0; j < 64u; j++) {
            rsqrt_one((i << 26) + j);
            rsqrt_one((i << 26) - 1u - j);
            rsqrt_one((i << 26) + (j << 10) + (rnd32() & 1023u));
            rsqrt_one((i << 26) - (j << 10) - (rnd32() & 1023u));
        }
    for (i = 0; i < 200000u; i++) rsqrt_one(rnd32());
    for (i = 0; i < 0x10000u; i++) rsqrt_one(0x40000000u + i);   /* y's cut at 2^16, out's at 2^31 */
    rsqrt_one(0xffffffffu);
    /* fr_dir3: the 32-bit words where v fits int32, the general form beyond */
    dir3_one(0, 0, 0);
    dir3_one(-2147483647 - 1, 0, 1);
    dir3_one(2147483647, -2147483647 - 1, 5);
    dir3_one((int64_t)1 << 31, 1, -1);
    dir3_one(1, 0, 0);
    dir3_one(0, -1, 0);
    for (i = 0; i < 30000u; i++) {
        int64_t a = rnd_wide(), b = rnd_wide(), c = rnd_wide();
        if (i & 1u) {   /* the common case: all three fit 32 bits */
            a = fr_asr(a, 31);
            b = fr_asr(b, 31 + (rnd32() & 7u));
            c = fr_asr(c, 31 + (rnd32() & 3u));
        }
        dir3_one(a, b, c);
    }
    {   /* fr_dir_dot: n along the axes at its longest, and random unit vectors a little long */
        static const int64_t axes[][3] = {
            {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, 0, -1}, {1, 1, 1}, {-1, 1, -1},
            {1073741823, 1073741823, 1073741823}, {-1073741823, 1073741823, -1073741823},
            {1073741823, 65535, 65535}, {-1073741823, -65535, 65535}, {0, 0, 0},
            {(int64_t)1 << 40, 3, -5}, {-((int64_t)1 << 61), (int64_t)1 << 33, 1},
        };
        int32_t big = (int32_t)1 << 30, longest = big + (big >> 8);
        for (i = 0; i < sizeof axes / sizeof axes[0]; i++) {
            dir_dot_one(axes[i], longest, 0, 0);
            dir_dot_one(axes[i], -longest, 0, 0);
            dir_dot_one(axes[i], longest - 1, 0, 0);
            dir_dot_one(axes[i], 0, -longest + 1, 0);
            dir_dot_one(axes[i], 0, 0, longest);
            dir_dot_one(axes[i], 620000000, 620000000, 620000000);
            dir_dot_one(axes[i], -620000000, 620000000, -620000000);
            dir_dot_one(axes[i], 1, -1, 0);
        }
    }
    for (i = 0; i < 60000u; i++) {
        int64_t v[3], u[3];
        int32_t n[3];
        unsigned k;
        for (k = 0; k < 3; k++) {
            v[k] = rnd_wide();
            u[k] = rnd_wide();
            if (i & 1u) v[k] = fr_asr(v[k], 31 + (rnd32() & 7u));
        }
        fr_unit3(u, n);
        for (k = 0; k < 3; k++)   /* up to 2^-8 longer */
            n[k] = (int32_t)(n[k] + fr_asr((int64_t)n[k] * (int32_t)(rnd32() & 0xffu), 16));
        dir_dot_one(v, n[0], n[1], n[2]);
    }
    for (i = 0; i < 20u; i++)
        for (j = 0; j < 70u; j++) {   /* 0, 1.0, their neighbours, and the exponents to 69 */
            static const uint32_t xs[] = {0u, 1u, 2u, 0x3fffffffu, 0x40000000u, 0x3ffff000u, 0x20000000u,
                                          0x2aaaaaabu, 0x3f000000u, 0x30000001u, 0x10000u, 0xffffu,
                                          0x3ffffffeu, 0x3fff0000u, 0x1ffffu, 0x7fff8000u >> 1,
                                          0x3ffe0001u, 0x38000000u, 0x3c000000u, 0x3e000000u};
            pow_one(xs[i], j);
        }
    for (i = 0; i < 40000u; i++) {
        uint32_t x = rnd32() >> 2, n = rnd32() & ((i & 1u) ? 0x3ffu : 0xffffu);
        if (i & 2u) x = 0x40000000u - (x >> (rnd32() & 31u));   /* near 1.0, the long powers */
        pow_one(x > 0x40000000u ? 0x40000000u : x, n);
    }
    {
        static const int64_t m128[] = {0, 1, -1, 2, 0xffffffff, -0xffffffffLL, (int64_t)1 << 32,
                                       -((int64_t)1 << 32), 0x7fffffffffffffffLL, -0x7fffffffffffffffLL,
                                       0x7fffffff00000000LL, 0x00000000ffffffffLL, 0x7fff0000ffff0000LL,
                                       -0x0000ffff0000ffffLL, 0x123456789abcdefLL};
        for (i = 0; i < sizeof m128 / sizeof m128[0]; i++)
            for (j = 0; j < sizeof m128 / sizeof m128[0]; j++) mul128_one(m128[i], m128[j]);
    }
    for (i = 0; i < 30000u; i++) mul128_one(rnd_wide() * 2 + (int64_t)(rnd32() & 1u), rnd_wide());
    for (i = 0; i < 40000u; i++) {   /* fr_dot3_q30 over |a_i|, |b_i| < 2^30.5: middle sums that overflow 32 bits */
        int32_t a[3], b[3];
        unsigned k;
        int64_t sum = 0;
        for (k = 0; k < 3; k++) {
            a[k] = (int32_t)(rnd32() % 0xb504f334u) - 0x5a82799a;
            b[k] = (int32_t)(rnd32() % 0xb504f334u) - 0x5a82799a;
            if (i & 1u) a[k] = (int32_t)((uint32_t)a[k] | 0xffffu);   /* the low half at its largest */
            sum += fr_smul32_c(a[k], b[k]);
        }
        sa = a[0];
        a[0] = sa;
        check(fr_dot3_q30(a, b) == fr_rsr_up(sum, FR_UNIT_FRAC));
    }
    for (i = 0; i < 20000u; i++) row_step_one();
    for (i = 0; i < 64u; i++) {   /* powers of two, their neighbours, squares and theirs */
        uint64_t p = (uint64_t)1 << i, q = (uint64_t)(uint32_t)(rnd32() | 1u) >> (i / 2);
        isqrt_one(p);
        isqrt_one(p - 1u);
        isqrt_one(p + 1u);
        isqrt_one(q * q);
        isqrt_one(q * q - 1u);
        isqrt_one(q * q + 1u);
    }
    isqrt_one(~(uint64_t)0);
    isqrt_one((uint64_t)0xffffffffu * 0xffffffffu);
    for (i = 0; i < 20000u; i++) {
        uint64_t x = ((uint64_t)rnd32() << 32) | rnd32();
        isqrt_one(x >> (rnd32() & 63u));
    }
    for (i = 0; i < 20000u; i++) {   /* x < 2^126 at every scale */
        uint64_t hi = (((uint64_t)rnd32() << 32) | rnd32()) >> (2u + (rnd32() % 62u));
        uint64_t lo = ((uint64_t)rnd32() << 32) | rnd32();
        if (i & 1u) hi = 0;
        isqrt128_one(lo, hi);
    }
    for (i = 0; i < 3000u; i++) {   /* cuts that are squares and their neighbours (walk's ends) */
        uint64_t q = (uint64_t)((rnd32() >> 2) | 0x40000000u), sq = q * q;   /* 61-62 bits */
        unsigned k = 1u + (rnd32() % 32u), d;
        for (d = 0; d < 3; d++) {
            uint64_t cut = sq - 1u + d;
            uint64_t lo = 2 * k < 64 ? cut << (2 * k) : 0, hi = 2 * k < 64 ? cut >> (64 - 2 * k) : cut << (2 * k - 64);
            isqrt128_one(lo | (rnd32() & ((1u << (k < 16 ? 2 * k : 31)) - 1u)), hi);
        }
    }
    isqrt128_one(~(uint64_t)0, ((uint64_t)1 << 62) - 1u);
    isqrt128_one(0, (uint64_t)1 << 61);
    isqrt128_one(0, 0);
    put_s("thumb1: ");
    put_u32(checks);
    put_s(" checks, ");
    put_u32(failures);
    put_s(" failures\n");
    /* SYS_EXIT, its reason by value on AArch32: QEMU exits 0 for
     * ADP_Stopped_ApplicationExit, 1 for any other */
    semihost(0x18u, failures ? 0x20023u : 0x20026u);
    for (;;) {}
}

/* the vector table's first two words; crt0.c's Reset_Handler sets up .data
 * and .bss (sections.ld, with the micro:bit's memory.ld) and calls main */
extern uint32_t __stack_top[];
void Reset_Handler(void);
__attribute__((section(".vectors"), used))
static const struct { uint32_t *sp; void (*reset)(void); } vectors = {__stack_top, Reset_Handler};
