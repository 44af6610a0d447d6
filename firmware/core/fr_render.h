/* fr_render.h - one scanline at a time.
 *
 *     static fr_renderer r;                 // caller-owned, no malloc
 *     if (fr_render_begin(&r, &scene) == FR_OK)
 *         for (j = 0; j < h; j++) fr_render_row(&r, j, line);
 *
 * The renderer keeps per-sphere constants for the frame and per-sphere
 * forward-difference state for the current row: O(spheres) + the caller's
 * O(width) line, never a frame buffer. Rows may be rendered in any order
 * and again: a row depends only on the scene and its index. */
#ifndef FR_RENDER_H
#define FR_RENDER_H

#include "fr_scene.h"

typedef struct {
    int32_t m[3];        /* viewer - centre, Q.8 */
    int64_t c;           /* |m|^2 - R^2, Q.16: sign says viewer outside */
    int64_t step_bh;     /* change of d.m per pixel step, Q.16 */
    fr_i128 d2;          /* constant second difference of the discriminant */
    int64_t r2;          /* R^2, Q.16 */
    int32_t ka_col[3];   /* ka * colour, Q.16 */
    int32_t kd_col[3];   /* kd * colour, Q.16 (lit light) */
    int32_t kdsd_col[3]; /* sd * kd * colour, Q.16 (blocked light) */
    int32_t ks255;       /* ks * 255, Q.16; 0 means no highlight work */
} fr_sphere_prep;

typedef struct {
    fr_i128 disc;        /* discriminant at the current pixel, Q.32, exact */
    fr_i128 ddisc;       /* its first forward difference */
    int64_t bh;          /* d.m at the current pixel, Q.16, exact */
} fr_sphere_row;

typedef struct {
    const fr_scene *scene;
    uint8_t fx;                          /* effects in use this frame */
    uint8_t bg[FR_MAX_LIGHTS + 1][3];    /* background by lit-light count */
    fr_sphere_prep prep[FR_MAX_SPHERES];
    fr_sphere_row row[FR_MAX_SPHERES];
} fr_renderer;

/* Checks the scene and prepares the frame. The scene must stay unchanged
 * while rows are rendered. */
FR_WARN_UNUSED int fr_render_begin(fr_renderer *r, const fr_scene *s);

/* Renders row j (0 = top) as width RGB888 triples into rgb. */
FR_WARN_UNUSED int fr_render_row(fr_renderer *r, uint16_t j, uint8_t *rgb);

#endif
