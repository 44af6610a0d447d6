/* fr_scene.c - range checks of a decoded scene against the profile. */
#include "fr_scene.h"

static bool coord_ok(int32_t v)
{
    return v >= -FR_COORD_MAX && v <= FR_COORD_MAX;
}

static bool coef_ok(int32_t k, int32_t max)
{
    return k >= 0 && k <= max;
}

/* the field's name is an FR_STR string (in flash where the port keeps
 * constants there: fr_util.h) */
#define FAIL(err, name, idx) \
    return fail((err), FR_STR(name), (idx), bad_field, bad_index)

FR_WARN_UNUSED static int fail(int err, const char *name, int idx, const char **bad_field,
                int *bad_index)
{
    if (bad_field) *bad_field = name;
    if (bad_index) *bad_index = idx;
    return err;
}

int fr_scene_check(const fr_scene *s, const char **bad_field, int *bad_index)
{
    int i, k;
    if (s->width < 1 || s->width > FR_MAX_WIDTH) FAIL(FR_ERR_NOMEM, "width", -1);
    if (s->height < 1 || s->height > 4096) FAIL(FR_ERR_RANGE, "height", -1);
    for (k = 0; k < 3; k++)
        if (!coord_ok(s->viewer[k])) FAIL(FR_ERR_RANGE, "viewer", -1);
    if (s->viewer[2] <= 0) FAIL(FR_ERR_RANGE, "viewer", -1);
    if (s->effects & ~(FR_FX_DIFFUSE | FR_FX_SHADOWS | FR_FX_HIGHLIGHTS))
        FAIL(FR_ERR_INVAL, "effects", -1);
    if ((s->effects & (FR_FX_SHADOWS | FR_FX_HIGHLIGHTS)) &&
        !(s->effects & FR_FX_DIFFUSE))
        FAIL(FR_ERR_INVAL, "effects", -1);
    if ((s->effects & FR_FX_DIFFUSE) && !FR_FEATURE_DIFFUSE)
        FAIL(FR_ERR_NOTSUP, "effects.diffuse", -1);
    if ((s->effects & FR_FX_SHADOWS) && !FR_FEATURE_SHADOWS)
        FAIL(FR_ERR_NOTSUP, "effects.shadows", -1);
    if ((s->effects & FR_FX_HIGHLIGHTS) && !FR_FEATURE_HIGHLIGHTS)
        FAIL(FR_ERR_NOTSUP, "effects.highlights", -1);
    if (!coef_ok(s->shadow_bg, FR_COEF_ONE)) FAIL(FR_ERR_RANGE, "shadow.background", -1);
    if (!coef_ok(s->shadow_sd, FR_COEF_ONE)) FAIL(FR_ERR_RANGE, "shadow.sphere_diffuse", -1);
    if (s->nlights < 1 || s->nlights > 4) FAIL(FR_ERR_RANGE, "lights", -1);
    if (s->nlights > FR_MAX_LIGHTS)
        FAIL(FR_MAX_LIGHTS == 1 ? FR_ERR_NOTSUP : FR_ERR_NOMEM, "lights", -1);
    for (i = 0; i < s->nlights; i++) {
        for (k = 0; k < 3; k++)
            if (!coord_ok(s->lights[i][k])) FAIL(FR_ERR_RANGE, "lights.position", i);
        if (s->lights[i][2] <= 0) FAIL(FR_ERR_RANGE, "lights.position", i);
    }
    if (s->nspheres > FR_MAX_SPHERES) FAIL(FR_ERR_NOMEM, "spheres", -1);
    for (i = 0; i < s->nspheres; i++) {
        const fr_sphere *sp = &s->spheres[i];
        for (k = 0; k < 3; k++)
            if (!coord_ok(sp->center[k])) FAIL(FR_ERR_RANGE, "spheres.center", i);
        if (sp->radius <= 0 || sp->radius > FR_COORD_MAX)
            FAIL(FR_ERR_RANGE, "spheres.radius", i);
        if (!coef_ok(sp->ks, 2 * FR_COEF_ONE)) FAIL(FR_ERR_RANGE, "spheres.ks", i);
        if (!coef_ok(sp->ka, 2 * FR_COEF_ONE)) FAIL(FR_ERR_RANGE, "spheres.ka", i);
        if (!coef_ok(sp->kd, 2 * FR_COEF_ONE)) FAIL(FR_ERR_RANGE, "spheres.kd", i);
        if (sp->n < 1 || sp->n > 4096) FAIL(FR_ERR_RANGE, "spheres.n", i);
    }
    return FR_OK;
}
