/* fr_scene_decode.h - SCENE_HEADER and SCENE_SPHERES bodies into fr_scene.
 * Every length is checked before a byte is read; every value is range-checked
 * (fr_scene_check) before the renderer sees it. */
#ifndef FR_SCENE_DECODE_H
#define FR_SCENE_DECODE_H
#include "../core/fr_scene.h"

/* Decodes a header body; resets the sphere count received to 0. */
FR_WARN_UNUSED int fr_scene_decode_header(fr_scene *s, const uint8_t *body,
                                          size_t n, const char **bad);

/* Decodes a spheres body starting at *received (which it advances). */
FR_WARN_UNUSED int fr_scene_decode_spheres(fr_scene *s, uint16_t *received,
                                           const uint8_t *body, size_t n,
                                           const char **bad);
#endif
