#include "fr_scene_decode.h"
#include "fr_wire.h"

int fr_scene_decode_header(fr_scene *s, const uint8_t *b, size_t n,
                           const char **bad)
{
    int i, k;
    uint8_t nl;
    if (n < FR_SCENE_HEADER_FIXED) { *bad = FR_STR("header"); return FR_ERR_INVAL; }
    nl = b[30];
    if (nl < 1 || nl > 4) { *bad = FR_STR("lights"); return FR_ERR_RANGE; }
    if (nl > FR_MAX_LIGHTS) {
        *bad = FR_STR("lights");
        return FR_MAX_LIGHTS == 1 ? FR_ERR_NOTSUP : FR_ERR_NOMEM;
    }
    if (n != FR_SCENE_HEADER_FIXED + (size_t)nl * FR_LIGHT_BYTES) {
        *bad = FR_STR("header"); return FR_ERR_INVAL;
    }
    s->width = fr_get_u16(b);
    s->height = fr_get_u16(b + 2);
    for (k = 0; k < 3; k++) s->viewer[k] = fr_get_i32(b + 4 + 4 * k);
    for (k = 0; k < 3; k++) s->background[k] = b[16 + k];
    s->effects = b[19];
    s->shadow_bg = fr_get_i32(b + 20);
    s->shadow_sd = fr_get_i32(b + 24);
    /* b[28..29] reserved, must be zero */
    if (b[28] != 0 || b[29] != 0) { *bad = FR_STR("header"); return FR_ERR_INVAL; }
    s->nlights = nl;
    s->nspheres = fr_get_u16(b + 31);
    if (s->nspheres > FR_MAX_SPHERES) { *bad = FR_STR("spheres"); return FR_ERR_NOMEM; }
    for (i = 0; i < nl; i++)
        for (k = 0; k < 3; k++)
            s->lights[i][k] = fr_get_i32(b + FR_SCENE_HEADER_FIXED + 12 * i + 4 * k);
    return FR_OK;
}

int fr_scene_decode_spheres(fr_scene *s, uint16_t *received, const uint8_t *b,
                            size_t n, const char **bad)
{
    uint16_t first, count, i;
    int k;
    if (n < 2 || (n - 2) % FR_SPHERE_BYTES != 0) { *bad = FR_STR("spheres"); return FR_ERR_INVAL; }
    first = fr_get_u16(b);
    count = (uint16_t)((n - 2) / FR_SPHERE_BYTES);
    if (first != *received) { *bad = FR_STR("spheres.order"); return FR_ERR_INVAL; }
    if ((uint32_t)first + count > s->nspheres) { *bad = FR_STR("spheres"); return FR_ERR_NOMEM; }
    b += 2;
    for (i = 0; i < count; i++, b += FR_SPHERE_BYTES) {
        fr_sphere *sp = &s->spheres[first + i];
        for (k = 0; k < 3; k++) sp->center[k] = fr_get_i32(b + 4 * k);
        sp->radius = fr_get_i32(b + 12);
        for (k = 0; k < 3; k++) sp->color[k] = b[16 + k];
        sp->ks = fr_get_i32(b + 19);
        sp->ka = fr_get_i32(b + 23);
        sp->kd = fr_get_i32(b + 27);
        sp->n = fr_get_u16(b + 31);
    }
    *received = (uint16_t)(first + count);
    return FR_OK;
}
