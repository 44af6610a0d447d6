/* on_target.h - what the tests that run on an emulated chip share (tests/c/
 * thumb1_tests.c under QEMU, avr_arith_tests.c under simavr): their counters
 * and a 32-bit xorshift, cheap on cores without 64-bit shifts and the same
 * sequence every run, so a failure replays. The tests report the counts. */
#ifndef ON_TARGET_H
#define ON_TARGET_H

#include <stdint.h>

static uint32_t checks, failures;
static uint32_t state = 0x9E3779B9u;

static uint32_t rnd32(void)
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

#endif
