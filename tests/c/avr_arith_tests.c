/* The AVR-only arithmetic of fr_fixed.h, run on the ATmega328P itself (under
 * simavr: tests/test_uno.py): the libgcc calls and MULS routine behind
 * FR_MUL16U/FR_MUL16S, the in-line FR_MUL16U_NOW, the unrolled shifts, and
 * fx64's 32x32 -> 64 products (fr_avr_umul32, fr_avr_smul32), its 64-bit
 * shifts (fr_asr, fr_rsr_up, fr_shl, fr_u64_rsr_up, fr_top32) and fr_clz64, fk_cut's
 * fr_avr_cut32, fr_rsqrt32's assembly (against its C), and its exact
 * 64x64 -> 128 one (fr_mul128 by fr_avr_mac64) and 128-bit sums,
 * each against what avr-gcc computes from plain C (its own 32-bit multiply
 * and shift loops), over edge and pseudo-random operands. The host's tests
 * (arith_tests.c) never reach these paths. Prints one line on USART0:
 * "avr-arith: CHECKS checks, FAILURES failures". */
#include <avr/io.h>
#include <stdint.h>
#include <string.h>

#include "../../firmware/core/fr_fixed.h"
#include "../../firmware/core/fr_render.h"   /* fx64's fk_seg_misses and its C (FR_AVR_REF) */
#include "on_target.h"

#define UBRR ((F_CPU + 4UL * 115200UL) / (8UL * 115200UL) - 1UL)

static void put(char c)
{
    while (!(UCSR0A & _BV(UDRE0))) {}
    UDR0 = (uint8_t)c;
}

static void put_u32(uint32_t v)
{
    char d[10];
    int n = 0;
    do { d[n++] = (char)('0' + v % 10u); v /= 10u; } while (v);
    while (n) put(d[--n]);
}

static void put_s(const char *s)
{
    while (*s) put(*s++);
}

/* operands the compiler cannot see through, so the macros take their
 * run-time paths */
static volatile uint16_t va, vb;
static volatile uint32_t vx;
static volatile uint8_t vs;

static void products(uint16_t a, uint16_t b)
{
    uint16_t x, y;
    va = a;
    vb = b;
    x = va;
    y = vb;
    check(FR_MUL16U(x, y) == (uint32_t)x * (uint32_t)y);
    check(FR_MUL16U_NOW(x, y) == (uint32_t)x * (uint32_t)y);
    check(FR_MUL16S(x, y) == (int32_t)(int16_t)x * (int32_t)(int16_t)y);
}

/* fr_umul32 and fr_smul32 (the assembly routines) against avr-gcc's own
 * 64-bit multiply of the widened operands */
static void wide_products(uint32_t a, uint32_t b)
{
    uint32_t x, y;
    vx = a;
    x = vx;
    vx = b;
    y = vx;
    check(fr_umul32(x, y) == (uint64_t)x * (uint64_t)y);
    check(fr_smul32((int32_t)x, (int32_t)y) == (int64_t)(int32_t)x * (int64_t)(int32_t)y);
}

/* fr_mul128 against the product by 32-bit halves in avr-gcc's 64-bit C */
static void wide128(uint64_t a, uint64_t b, int neg_a, int neg_b)
{
    uint64_t a0, a1, b0, b1, p00, p01, p10, p11, mid, lo, hi;
    fr_i128 r;
    a &= ~((uint64_t)1 << 63);   /* magnitudes below 2^63, as the contract says */
    b &= ~((uint64_t)1 << 63);
    a0 = (uint32_t)a; a1 = a >> 32; b0 = (uint32_t)b; b1 = b >> 32;
    p00 = a0 * b0; p01 = a0 * b1; p10 = a1 * b0; p11 = a1 * b1;
    mid = (p00 >> 32) + (uint32_t)p01 + (uint32_t)p10;
    lo = (uint32_t)p00 | (mid << 32);
    hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
    if (neg_a != neg_b) {   /* two's complement of (hi, lo) */
        lo = ~lo + 1u;
        hi = ~hi + (lo == 0 ? 1u : 0u);
    }
    r = fr_mul128(neg_a ? -(int64_t)a : (int64_t)a, neg_b ? -(int64_t)b : (int64_t)b);
    check(r.lo == lo && r.hi == hi);
    /* fr_i128_mac: the same product added in place to a value with a carry to run */
    r.lo = ~(uint64_t)0 - (a ^ b);
    r.hi = a + b;
    {
        uint64_t want_lo = r.lo + lo, want_hi = r.hi + hi + (want_lo < r.lo ? 1u : 0u);
        fr_i128_mac(&r, neg_a ? -(int64_t)a : (int64_t)a, neg_b ? -(int64_t)b : (int64_t)b);
        check(r.lo == want_lo && r.hi == want_hi);
    }
    /* fr_u64_bits (fr_top32 on the AVR) against the library's shift */
    check(fr_u64_bits(a ^ b, (unsigned)(lo % 33u)) == (uint32_t)((a ^ b) >> (lo % 33u)));
}

/* fr_i128_add/sub/neg and fr_i128_add_to (the byte loops) against two-word C with its carries */
static void sums128(fr_i128 x, fr_i128 y)
{
    fr_i128 s = fr_i128_add(x, y), d = fr_i128_sub(x, y), n = fr_i128_neg(y), t = x;
    uint64_t lo = x.lo + y.lo, hi = x.hi + y.hi + (lo < x.lo ? 1u : 0u);
    check(s.lo == lo && s.hi == hi);
    fr_i128_add_to(&t, &y);
    check(t.lo == lo && t.hi == hi);
    lo = x.lo - y.lo;
    hi = x.hi - y.hi - (x.lo < y.lo ? 1u : 0u);
    check(d.lo == lo && d.hi == hi);
    lo = 0u - y.lo;
    hi = 0u - y.hi - (y.lo != 0 ? 1u : 0u);
    check(n.lo == lo && n.hi == hi);
}

#define SHR_C(s) check(fr_shr32(x, s) == x >> (s))

static void shifts(uint32_t v)
{
    uint32_t x;
    unsigned s;
    vx = v;
    x = vx;
    SHR_C(0); SHR_C(1); SHR_C(2); SHR_C(3); SHR_C(4); SHR_C(5); SHR_C(6); SHR_C(7);
    SHR_C(8); SHR_C(9); SHR_C(10); SHR_C(11); SHR_C(12); SHR_C(13); SHR_C(14); SHR_C(15);
    SHR_C(16); SHR_C(17); SHR_C(18); SHR_C(19); SHR_C(20); SHR_C(21); SHR_C(22); SHR_C(23);
    SHR_C(24); SHR_C(25); SHR_C(26); SHR_C(27); SHR_C(28); SHR_C(29); SHR_C(30); SHR_C(31);
    for (s = 0; s < 32; s++) {
        vs = (uint8_t)s;
        check(fr_shr32_v(x, vs) == x >> s);
        check(fr_shl32_v(x, vs) == x << s);
        /* fr_avr_cut32 (fk_cut): the magnitude's shift with x's sign, as bit patterns */
        check((uint32_t)fr_avr_cut32((int32_t)x, vs) ==
              (x >> 31 ? 0u - ((0u - x) >> s) : x >> s));
    }
}

/* fr_w2_rsr_up against the same rounding in 64 bits, within its contract:
 * (hi, lo) + 2^(s-1) < 2^64 and a result that fits 32 bits */
static void rounding(uint32_t hi, uint32_t lo, unsigned s)
{
    uint64_t w = ((uint64_t)hi << 32) | lo, want;
    if (s == 0) {
        want = lo;
    } else {
        if (w > UINT64_MAX - ((uint64_t)1 << (s - 1))) return;
        want = (w + ((uint64_t)1 << (s - 1))) >> s;
        if (want > UINT32_MAX) return;
    }
    vs = (uint8_t)s;
    check(fr_w2_rsr_up(hi, lo, vs) == (uint32_t)want);
}

/* fr_u64_rsr_up (1 <= s <= 32, a result below 2^32) and fr_top32 (e < 64), the
 * register routines of fr_fixed.c, against the library's 64-bit shifts */
uint32_t fr_rsqrt32_ref(uint32_t x);
uint32_t fr_isqrt64_ref(uint64_t x);

static volatile uint64_t vq;

/* fr_isqrt64's assembly against its C, and the floor it promises */
static void isqrt64_pair(uint64_t x)
{
    uint32_t r;
    vq = x;
    r = fr_isqrt64(vq);
    check(r == fr_isqrt64_ref(vq));
    check((uint64_t)r * r <= x && (r == 0xFFFFFFFFu || ((uint64_t)r + 1) * ((uint64_t)r + 1) > x));
}

/* fk_seg_misses (fr_avr_seg_misses) against its C on a sphere, a light and a
 * segment direction as the renderer makes them: |C|, |L|, R < 2^27, v's top
 * component in [2^13, 2^14) (fk_seg_ready), vv = |v|^2, a slack of 16 and up */
static void seg_misses_pair(int32_t cx, int32_t cy, int32_t cz, int32_t r, const int32_t l[3],
                            int16_t v0, int16_t v1, int16_t v2, uint32_t slack)
{
    fr_sphere sp;
    fk_seg g;
    memset(&sp, 0, sizeof sp);
    memset(&g, 0, sizeof g);
    sp.center[0] = cx;
    sp.center[1] = cy;
    sp.center[2] = cz;
    sp.radius = r;
    g.light = l;
    g.v[0] = v0;
    g.v[1] = v1;
    g.v[2] = v2;
    g.vv = (uint32_t)((int32_t)v0 * v0 + (int32_t)v1 * v1 + (int32_t)v2 * v2);
    g.slack = slack;
    check(fk_seg_misses(&g, &sp) == fk_seg_misses_ref(&g, &sp));
}

static int32_t rnd_coord(unsigned bits)   /* |x| < 2^bits */
{
    uint32_t m = rnd32() >> (32u - bits);
    return rnd32() & 1u ? -(int32_t)m : (int32_t)m;
}

static int16_t rnd_v(void)
{
    return (int16_t)rnd_coord(14);
}

static void rsqrt_pair(uint32_t x)
{
    vx = x;
    check(fr_rsqrt32(vx) == fr_rsqrt32_ref(vx));
}

static void wide_shifts(uint64_t x, unsigned s)
{
    unsigned e = s % 64u, r = s % 32u + 1u;
    uint64_t want = x > UINT64_MAX - ((uint64_t)1 << (r - 1)) ? 0 : (x + ((uint64_t)1 << (r - 1))) >> r;
    vs = (uint8_t)e;
    check(fr_top32(x, vs) == (uint32_t)((x << e) >> 32));
    if (x != 0) {   /* fr_clz64: the first set bit from the top */
        unsigned n = fr_clz64(x);
        check(n < 64 && (x << n) >> 63 == 1u);
    }
    vs = (uint8_t)r;
    if (want != 0 && want <= UINT32_MAX) check(fr_u64_rsr_up(x, vs) == (uint32_t)want);
}

/* fr_asr, fr_rsr_up and fr_shl (the register routines) against the C's
 * magnitudes and the library's shifts, both signs, 0 <= s < 64 */
static void signed_shifts(int64_t x, unsigned s)
{
    uint64_t m = x < 0 ? 0u - (uint64_t)x : (uint64_t)x;
    int64_t floor_ = x >= 0 ? (int64_t)(m >> s) : -(int64_t)((m - 1u) >> s) - 1;
    vs = (uint8_t)s;
    check(fr_asr(x, vs) == floor_);
    check((uint64_t)fr_shl(x, vs) == (uint64_t)x << s);   /* the pattern, as the C's wrap-free product */
    if (s >= 1 && x < INT64_MAX - ((int64_t)1 << (s - 1))) {
        int64_t y = x + ((int64_t)1 << (s - 1));
        uint64_t my = y < 0 ? 0u - (uint64_t)y : (uint64_t)y;
        check(fr_rsr_up(x, vs) == (y >= 0 ? (int64_t)(my >> s) : -(int64_t)((my - 1u) >> s) - 1));
    }
}

int main(void)
{
    static const uint16_t edge[] = { 0, 1, 2, 0x7F, 0x80, 0xFF, 0x100, 0x7FFF, 0x8000, 0x8001,
                                     0xFF00, 0xFFFE, 0xFFFF };
    unsigned i, j;
    long k;
    UCSR0A = _BV(U2X0);
    UBRR0H = (uint8_t)(UBRR >> 8);
    UBRR0L = (uint8_t)UBRR;
    UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
    UCSR0B = _BV(TXEN0);
    for (i = 0; i < sizeof edge / sizeof edge[0]; i++)
        for (j = 0; j < sizeof edge / sizeof edge[0]; j++) products(edge[i], edge[j]);
    for (k = 0; k < 20000; k++) {
        uint32_t r = rnd32();
        products((uint16_t)r, (uint16_t)(r >> 16));
    }
    for (i = 0; i < sizeof edge / sizeof edge[0]; i++)
        for (j = 0; j < sizeof edge / sizeof edge[0]; j++) {
            uint32_t a = edge[i], b = edge[j];
            wide_products(a << 16 | b, b << 16 | a);
            wide_products(a, b << 16 | b);
            wide_products(a << 16 | 0xFFFFu, b << 16);
        }
    for (k = 0; k < 5000; k++) {
        uint32_t a = rnd32(), b = rnd32();
        wide_products(a, b);
        wide_products(a >> (k % 32), b);
    }
    for (k = 0; k < 3000; k++) {
        uint64_t a = (uint64_t)rnd32() << 32 | rnd32(), b = (uint64_t)rnd32() << 32 | rnd32();
        unsigned sa = (unsigned)(rnd32() % 64u), sb = (unsigned)(rnd32() % 64u);
        wide128(a >> sa, b >> sb, (int)(k & 1), (int)((k >> 1) & 1));
    }
    for (k = 0; k < 2000; k++) {
        fr_i128 x, y;
        x.lo = (uint64_t)rnd32() << 32 | rnd32();
        x.hi = (uint64_t)rnd32() << 32 | rnd32();
        y.lo = k & 1 ? 0u - x.lo : (uint64_t)rnd32() << 32 | rnd32();   /* a carry out of lo */
        y.hi = (uint64_t)rnd32() << 32 | rnd32();
        sums128(x, y);
    }
    wide128(0, 0, 0, 1);
    wide128(~(uint64_t)0, ~(uint64_t)0, 1, 1);
    wide128(~(uint64_t)0, 1, 1, 0);
    for (k = 0; k < 600; k++) {
        uint32_t r = rnd32();
        shifts(r >> (k % 32));
    }
    for (k = 0; k < 3000; k++) {
        uint32_t hi = rnd32(), lo = rnd32();
        unsigned s = (unsigned)(rnd32() % 64u);
        rounding(hi >> (rnd32() % 32u), lo, s);
    }
    for (k = 0; k < 4000; k++) {
        uint64_t x = (uint64_t)rnd32() << 32 | rnd32();
        unsigned s = (unsigned)(rnd32() % 256u);
        wide_shifts(x >> (s / 4u), s);
        wide_shifts(x >> (32u + s % 32u), s);   /* within fr_u64_rsr_up's contract at every s */
    }
    for (k = 0; k < 3000; k++) {
        uint64_t x = (uint64_t)rnd32() << 32 | rnd32();
        unsigned s = (unsigned)(rnd32() % 64u);
        int64_t v = (int64_t)((x >> (k % 64)) & (uint64_t)INT64_MAX);
        signed_shifts(k & 1 ? -v : v, s);
    }
    signed_shifts(-1, 0);
    signed_shifts(-1, 63);
    signed_shifts(INT64_MIN + 1, 63);
    signed_shifts(-((int64_t)1 << 40), 40);
    signed_shifts(-((int64_t)1 << 40) - 1, 40);
    wide_shifts(0xFFFFFFFFu, 0);                /* the rounding carry through every low byte */
    wide_shifts((uint64_t)0xFFFFFFFFu << 31, 31);
    /* fr_rsqrt32's assembly against its C (fr_rsqrt32_ref, FR_AVR_REF): both
     * ends, each knot and its neighbours, and random words of [2^30, 2^32) */
    for (k = 0; k < 48; k++) {
        uint32_t at = (uint32_t)(k + 16) << 26;
        rsqrt_pair(at);
        rsqrt_pair(at + 1u);
        rsqrt_pair(at - 1u >= 0x40000000u ? at - 1u : at);
        rsqrt_pair(at + 0x3FFFFFFu);
    }
    rsqrt_pair(0xFFFFFFFFu);
    for (k = 0; k < 20000; k++) rsqrt_pair(rnd32() | 0x40000000u);
    for (k = 0; k < 64; k++) {
        uint64_t b = (uint64_t)1 << k, q = (uint64_t)(uint32_t)(rnd32() >> (k % 32u));
        isqrt64_pair(b);
        isqrt64_pair(b - 1u);
        isqrt64_pair(b + 1u);
        isqrt64_pair(q * q);
        isqrt64_pair(q * q - 1u);
        isqrt64_pair(q * q + 2u * q);         /* (q + 1)^2 - 1 */
    }
    isqrt64_pair(0);
    isqrt64_pair(~(uint64_t)0);
    isqrt64_pair((uint64_t)0xFFFFFFFFu * 0xFFFFFFFFu);
    for (k = 0; k < 5000; k++) {
        uint64_t x = (uint64_t)rnd32() << 32 | rnd32();
        isqrt64_pair(x >> (rnd32() % 64u));
    }
    for (k = 0; k < 6000; k++) {
        static int32_t l[3];
        unsigned bits = 1u + (unsigned)(rnd32() % 27u);      /* from near to far */
        int16_t v0 = rnd_v(), v1 = rnd_v(), v2 = (int16_t)(8192 + (int16_t)(rnd32() % 8192u));
        l[0] = rnd_coord(bits);
        l[1] = rnd_coord(bits);
        l[2] = rnd_coord(bits);
        seg_misses_pair(rnd_coord(bits), rnd_coord(bits), rnd_coord(bits),
                        (int32_t)(rnd32() >> (32u - bits)) + 1, l,
                        k & 1 ? v0 : v2, k & 2 ? v1 : (int16_t)-v2, k & 4 ? v2 : v0,
                        16u + (rnd32() >> (12u + (unsigned)(k % 20))));
        /* a near miss: the light on the line through the centre, shifted */
        seg_misses_pair(l[0] + (int32_t)v0 * 64, l[1] + (int32_t)v1 * 64, l[2] + (int32_t)v2 * 64,
                        (int32_t)(rnd32() >> 16) + 1, l, v0, v1, v2, 16u);
    }
    {
        static const int32_t l0[3] = {0, 0, 0};
        seg_misses_pair(0, 0, 0, 4096, l0, 100, 200, 9000, 16u);      /* top = 0 */
        seg_misses_pair(4096, 0, 0, 4096, l0, 0, 0, 0, 16u);          /* vv = 0 */
        seg_misses_pair(-((int32_t)1 << 26), ((int32_t)1 << 26) - 1, 5, (int32_t)1 << 26, l0, -16383, 16383, 8192,
                        (uint32_t)1 << 20);
    }
    put_s("avr-arith: ");
    put_u32(checks);
    put_s(" checks, ");
    put_u32(failures);
    put_s(" failures\n");
    for (;;) {}
}
