/* fr_fixed.c - wide multiply, integer square roots, normalisation. */
#include "fr_fixed.h"

static uint64_t mag64(int64_t x)
{
    return x < 0 ? (uint64_t)0 - (uint64_t)x : (uint64_t)x;
}

fr_i128 fr_mul128(int64_t a, int64_t b)
{
    uint64_t ua = mag64(a), ub = mag64(b);
    uint64_t a0 = ua & 0xffffffffu, a1 = ua >> 32;
    uint64_t b0 = ub & 0xffffffffu, b1 = ub >> 32;
    uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
    /* middle column: at most 3 * (2^32-1) summed into 64 bits, no overflow */
    uint64_t mid = (p00 >> 32) + (p01 & 0xffffffffu) + (p10 & 0xffffffffu);
    fr_i128 r;
    r.lo = (p00 & 0xffffffffu) | (mid << 32);
    r.hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
    if ((a < 0) != (b < 0)) r = fr_i128_neg(r);
    return r;
}

uint32_t fr_isqrt64(uint64_t x)
{
    uint64_t res = 0, bit = (uint64_t)1 << 62;
    while (bit > x) bit >>= 2;
    while (bit != 0) {
        if (x >= res + bit) {
            x -= res + bit;
            res = (res >> 1) + bit;
        } else {
            res >>= 1;
        }
        bit >>= 2;
    }
    return (uint32_t)res;
}

uint64_t fr_isqrt128(fr_i128 x)
{
    unsigned k = 0;
    /* shift right by 2k until the value fits 62 bits, then sqrt and scale
     * back by k: the discarded low bits cost < 2^-30 relative. */
    while (x.hi != 0 || (x.lo >> 62) != 0) {
        x.lo = (x.lo >> 2) | (x.hi << 62);
        x.hi >>= 2;
        k++;
    }
    return (uint64_t)fr_isqrt64(x.lo) << k;
}

void fr_unit3(const int64_t v[3], int32_t out[3])
{
    uint64_t m[3], top;
    int i;
    for (i = 0; i < 3; i++) m[i] = mag64(v[i]);
    top = m[0] > m[1] ? m[0] : m[1];
    if (m[2] > top) top = m[2];
    if (top == 0) {
        out[0] = out[1] = out[2] = 0;
        return;
    }
    /* bring the largest magnitude into [2^29, 2^30): the sum of squares then
     * stays below 2^62 and the length above 2^29, so 2^61/len fits 32 bits */
    while (top >= ((uint64_t)1 << 30)) {
        for (i = 0; i < 3; i++) m[i] >>= 1;
        top >>= 1;
    }
    while (top < ((uint64_t)1 << 29)) {
        for (i = 0; i < 3; i++) m[i] <<= 1;
        top <<= 1;
    }
    {
        uint64_t len = fr_isqrt64(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
        uint64_t inv = ((uint64_t)1 << 61) / len;
        for (i = 0; i < 3; i++) {
            int32_t c = (int32_t)((m[i] * inv + ((uint64_t)1 << 30)) >> 31);
            if (c > FR_UNIT_ONE) c = FR_UNIT_ONE;
            out[i] = v[i] < 0 ? -c : c;
        }
    }
}

int32_t fr_pow_q30(int32_t x, uint32_t n)
{
    int32_t result = FR_UNIT_ONE;
    while (n != 0) {
        if (n & 1u) result = fr_mul_q30(result, x);
        n >>= 1;
        if (n != 0) x = fr_mul_q30(x, x);
    }
    return result;
}
