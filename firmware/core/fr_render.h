/* fr_render.h - one scanline at a time.
 *
 *     static fr_renderer r;                 // caller-owned, no malloc
 *     if (fr_render_begin(&r, &scene) == FR_OK)
 *         for (j = 0; j < h; j++) err = fr_render_row(&r, j, line);
 *
 * The renderer keeps per-sphere constants and screen bounds for the frame and
 * per-sphere forward-difference state for the current row: O(spheres) plus
 * the caller's O(width) line, never a frame buffer. Rows may be rendered in
 * any order and again: a row depends only on the scene and its index.
 *
 * Work per pixel is only what the scene asked for: the effects are decided
 * once per frame, a sphere is visited only on the pixels its screen bounds
 * cover, and a shadow segment is tested only against spheres whose shadow
 * footprint from that light can contain it (fr_cull.h). */
#ifndef FR_RENDER_H
#define FR_RENDER_H

#include "fr_cull.h"
#include "fr_scene.h"
#include "fr_num.h"

/* plane shadows by runs: where the kernel has them and the build keeps them */
#define FR_USE_RUNS (FR_FEATURE_SHADOWS && FK_PLANE_RUNS && FR_BG_RUNS)

/* A sphere index: one byte on boards with at most 255 spheres (RAM is tight). */
#if FR_MAX_SPHERES <= 255
typedef uint8_t fr_sidx;
#else
typedef uint16_t fr_sidx;
#endif

typedef struct {
    const fr_scene *scene;
    uint8_t fx;                          /* effects in use this frame */
    uint8_t bg[FR_MAX_LIGHTS + 1][3];    /* background by lit-light count */
    fk_frame frame;                      /* the kernel's per-frame constants */
    fk_prep prep[FR_MAX_SPHERES];        /* ... and per-sphere ones */
    fr_box view_box[FR_MAX_SPHERES];     /* pixels whose ray can meet it */
    fr_sidx by_x0[FR_MAX_SPHERES];      /* sphere indices sorted by view_box.x0 */
    fk_row row[FR_MAX_SPHERES];          /* per-sphere state along the row */
    fr_sidx active[FR_MAX_SPHERES];     /* spheres whose box covers the pixel */
#if FR_FEATURE_SHADOWS
    fr_box light_box[FR_MAX_LIGHTS][FR_MAX_SPHERES]; /* shadow footprints */
    fr_sidx by_lx0[FR_MAX_LIGHTS][FR_MAX_SPHERES];  /* spheres by footprint x0, per frame */
    fr_sidx bg_cand[FR_MAX_LIGHTS][FR_MAX_SPHERES]; /* footprints on this row, by x0 */
    fr_sidx sp_cand[FR_MAX_LIGHTS][FR_MAX_SPHERES]; /* can shade this row's hits, by x0 */
    uint16_t n_bg[FR_MAX_LIGHTS], n_sp[FR_MAX_LIGHTS];
    int16_t sp_w[FR_MAX_LIGHTS];                     /* widest sp_cand footprint - 1 */
#if FR_USE_RUNS
    /* this row's run of plane pixels each footprint shadows (FK_RUN_NONE: test segments) */
    int16_t run_lo[FR_MAX_LIGHTS][FR_MAX_SPHERES], run_hi[FR_MAX_LIGHTS][FR_MAX_SPHERES];
#endif
#endif
} fr_renderer;

/* Checks the scene and prepares the frame. The scene must stay unchanged
 * while rows are rendered. */
FR_WARN_UNUSED int fr_render_begin(fr_renderer *r, const fr_scene *s);

/* Renders row j (0 = top) as width RGB888 triples into rgb. */
FR_WARN_UNUSED int fr_render_row(fr_renderer *r, uint16_t j, uint8_t *rgb);

#endif
