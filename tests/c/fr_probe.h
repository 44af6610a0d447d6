/* fr_probe.h - test-only hooks: what the renderer decided at each pixel of
 * the last row (sphere, inner/outer, t, normal, and per light N.L, lit, hf).
 * The probe library's build force-includes it (-include, Makefile), so the
 * firmware names no test file: fr_render.c's hooks default to nothing. */
#ifndef FR_PROBE_H
#define FR_PROBE_H
#include <stdint.h>

typedef struct {
    int32_t k;        /* visible sphere, -1 background */
    int32_t inner;
    int32_t t30;      /* t in Q.30 */
    int32_t n[3];     /* normal, Q.30 */
    int32_t fctr[4];  /* N.L, Q.30 (<= 0: no term, no shadow test) */
    int32_t lit[4];   /* 1 unless the segment to the light was blocked */
    int32_t hf[4];    /* highlight factor, Q.30 (0: none) */
    int32_t bg_lit;   /* background: lights whose segment is not blocked */
} fr_probe_rec;

extern fr_probe_rec fr_probe_row[4096];

/* fx64's hit (fr_num_fx64.h: t in Q.30, the Q.30 normal) */
#define FR_PROBE_HIT(i, k_, inner_, h_) \
    (fr_probe_row[i].k = (k_), fr_probe_row[i].inner = (inner_), \
     fr_probe_row[i].t30 = (int32_t)(h_)->t30, fr_probe_row[i].n[0] = (h_)->n[0], \
     fr_probe_row[i].n[1] = (h_)->n[1], fr_probe_row[i].n[2] = (h_)->n[2])
/* flat: which sphere is all there is (t and normal stay 0) */
#define FR_PROBE_FLAT(i, k_, inner_) \
    (fr_probe_row[i].k = (k_), fr_probe_row[i].inner = (inner_))
#define FR_PROBE_LIGHT(i, l, fctr_, lit_, hf_) \
    (fr_probe_row[i].fctr[l] = (int32_t)(fctr_), fr_probe_row[i].lit[l] = (lit_), \
     fr_probe_row[i].hf[l] = (int32_t)(hf_))
#define FR_PROBE_BG(i, lit_) (fr_probe_row[i].bg_lit = (lit_))

#endif
