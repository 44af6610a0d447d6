/* The AVR-only arithmetic of fr_fixed.h, run on the ATmega328P itself (under
 * simavr: tests/test_uno.py): the libgcc calls and MULS routine behind
 * FR_MUL16U/FR_MUL16S, the in-line FR_MUL16U_NOW, and the unrolled shifts,
 * each against what avr-gcc computes from plain C (its own 32-bit multiply
 * and shift loops), over edge and pseudo-random operands. The host's tests
 * (arith_tests.c) never reach these paths. Prints one line on USART0:
 * "avr-arith: CHECKS checks, FAILURES failures". */
#include <avr/io.h>
#include <stdint.h>

#include "../../firmware/core/fr_fixed.h"

#define UBRR ((F_CPU + 4UL * 115200UL) / (8UL * 115200UL) - 1UL)

static uint32_t checks, failures;
static uint32_t state = 0x9E3779B9u;

static uint32_t rnd32(void)   /* xorshift32: the same sequence every run */
{
    state ^= state << 13;
    state ^= state >> 17;
    state ^= state << 5;
    return state;
}

static void check(int ok)
{
    checks++;
    if (!ok) failures++;
}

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
    for (k = 0; k < 600; k++) {
        uint32_t r = rnd32();
        shifts(r >> (k % 32));
    }
    for (k = 0; k < 3000; k++) {
        uint32_t hi = rnd32(), lo = rnd32();
        unsigned s = (unsigned)(rnd32() % 64u);
        rounding(hi >> (rnd32() % 32u), lo, s);
    }
    put_s("avr-arith: ");
    put_u32(checks);
    put_s(" checks, ");
    put_u32(failures);
    put_s(" failures\n");
    for (;;) {}
}
