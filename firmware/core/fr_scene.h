/* fr_scene.h - the scene as the core holds it, already in the device's
 * number formats (fr_fixed.h). The host converts JSON to this; the core never
 * sees JSON or bytes on a wire. */
#ifndef FR_SCENE_H
#define FR_SCENE_H

#include "fr_config.h"
#include "fr_fixed.h"
#include "fr_err.h"

typedef struct {
    int32_t center[3];   /* Q.12 world units, |c| <= FR_COORD_MAX */
    int32_t radius;      /* Q.12, 0 < r <= FR_COORD_MAX */
    uint8_t color[3];    /* 0..255 */
    int32_t ks;          /* Q.16, 0..2.0 */
    int32_t ka, kd;      /* Q.16, 0..2.0 (scene default filled in by host) */
    uint16_t n;          /* highlight exponent 1..4096 */
} fr_sphere;

typedef struct {
    uint16_t width, height;      /* 1..FR_MAX_WIDTH, 1..4096 */
    int32_t viewer[3];           /* Q.12, viewer[2] > 0 */
    uint8_t background[3];
    uint8_t effects;             /* FR_FX_* */
    int32_t shadow_bg;           /* f, Q.16 in [0, 1] */
    int32_t shadow_sd;           /* sd, Q.16 in [0, 1] */
    uint8_t nlights;             /* 1..FR_MAX_LIGHTS */
    int32_t lights[FR_MAX_LIGHTS][3]; /* Q.12, z > 0 */
    uint16_t nspheres;           /* 0..FR_MAX_SPHERES */
    fr_sphere spheres[FR_MAX_SPHERES];
} fr_scene;

/* Checks every field against the profile's range and the compiled features.
 * Returns FR_OK or an error; *bad_field (if not NULL) names the culprit as a
 * short static string, and *bad_index the sphere or light it belongs to. */
FR_WARN_UNUSED int fr_scene_check(const fr_scene *s, const char **bad_field,
                                  int *bad_index);

#endif
