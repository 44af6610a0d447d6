/* span_check.h - what the span tests of every kernel share (fr_run.h): the
 * random rows they draw and the check that fk_run_find finds exactly the
 * run from any hint, and their CHECK. Include after fr_num.h. */
#ifndef SPAN_CHECK_H
#define SPAN_CHECK_H

#include <stdio.h>

#include "xorshift.h"

static unsigned long checks, failures;
#define CHECK(cond, ...)                                                      \
    do {                                                                      \
        checks++;                                                             \
        if (!(cond)) {                                                        \
            if (failures++ < 20) { printf("FAIL %s:%d: ", __FILE__, __LINE__); \
                                   printf(__VA_ARGS__); printf("\n"); }       \
        }                                                                     \
    } while (0)

/* a coordinate in Q.12 within [lo, hi) world units */
static int32_t coord(int32_t lo, int32_t hi)
{
    return (int32_t)(lo * 4096 + (int64_t)(rnd() % ((uint64_t)(hi - lo) * 4096)));
}

/* Row t of a sweep: a light, a sphere and a footprint [x0, x1] on row j;
 * false when the draw has no room. Scales go from a few units to the range's
 * limit; the sphere sits on the line from the light to a pixel near row j,
 * so most rows cross its shadow, and every tenth is anywhere. */
static bool span_row(int t, int32_t L[3], fr_sphere *sp, int32_t *x0, int32_t *x1, int32_t *j)
{
    int32_t big = t % 4 == 0 ? 40 : (t % 4 == 1 ? 600 : (t % 4 == 2 ? 5000 : 29000));
    int32_t width = 1 + (int32_t)(rnd() % 400);
    *j = (int32_t)(rnd() % 300);
    L[0] = coord(-big, big);
    L[1] = coord(-big, big);
    L[2] = coord(3, big + 4);
    sp->radius = (int32_t)(1 + rnd() % ((uint64_t)(big > 200 ? 200 : big) * 4096));
    if (t % 10 == 0) {
        sp->center[0] = coord(-big / 2, big / 2 + 1);
        sp->center[1] = coord(-big / 2, big / 2 + 1);
        sp->center[2] = (int32_t)(sp->radius + 4096 + rnd() % (uint64_t)(L[2] + 1));
        *x0 = (int32_t)(rnd() % (uint64_t)width);
        *x1 = *x0 + (int32_t)(rnd() % (uint64_t)(width - *x0));
    } else {
        double px = (double)(rnd() % 400), py = (double)*j, f;
        int32_t room = L[2] - 2 * sp->radius - 2 * 4096;
        if (room <= 0) return false;
        sp->center[2] = sp->radius + 4096 + (int32_t)(rnd() % (uint64_t)room);
        f = (double)(L[2] - sp->center[2]) / L[2];   /* from L toward the pixel */
        sp->center[0] = (int32_t)(L[0] + (px * 4096 - L[0]) * f);
        sp->center[1] = (int32_t)(L[1] + (py * 4096 + (double)(rnd() % 8192) - 4096 - L[1]) * f);
        *x0 = (int32_t)(px > 60 ? px - 60 : 0);
        *x1 = (int32_t)px + 60;
    }
    return true;
}

/* fk_run_find from five hints (none, the run itself, a random pair, an empty
 * one, far off) gives the run [run_lo, run_hi] found pixel by pixel, or an
 * empty answer inside [x0, x1] when pieces == 0 */
static void check_walk(const fk_run *g, int32_t x0, int32_t x1, int run_lo, int run_hi, int pieces)
{
    int16_t lo, hi;
    int h;
    for (h = 0; h < 5; h++) {
        if (h == 0) lo = FK_RUN_NONE, hi = 0;
        else if (h == 1) lo = (int16_t)run_lo, hi = (int16_t)run_hi;
        else if (h == 2) lo = (int16_t)(x0 + (int)(rnd() % (uint64_t)(x1 - x0 + 1))),
                         hi = (int16_t)(lo + (int)(rnd() % 40));
        else if (h == 3) hi = (int16_t)(x0 + (int)(rnd() % (uint64_t)(x1 - x0 + 1))),
                         lo = (int16_t)(hi + 1);
        else lo = (int16_t)(x1 + 50), hi = (int16_t)(x1 + 90);
        fk_run_find(g, x0, x1, &lo, &hi);
        if (pieces)
            CHECK(lo == run_lo && hi == run_hi, "hint %d: run [%d, %d], want [%d, %d]", h, lo, hi,
                  run_lo, run_hi);
        else
            CHECK(lo == hi + 1 && hi >= x0 && hi <= x1, "hint %d: [%d, %d] for no run", h, lo, hi);
    }
}

#endif
