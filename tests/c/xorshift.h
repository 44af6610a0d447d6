/* xorshift.h - the C tests' deterministic random numbers (xorshift64): the
 * same sequence on every run and machine, so a failure replays. A test sets
 * XORSHIFT_SEED before including this to draw its own sequence. */
#ifndef XORSHIFT_H
#define XORSHIFT_H

#include <stdint.h>

#ifndef XORSHIFT_SEED
#define XORSHIFT_SEED 0x9E3779B97F4A7C15u
#endif

static uint64_t rng_state = XORSHIFT_SEED;

static uint64_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}

#endif
