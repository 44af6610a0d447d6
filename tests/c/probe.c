/* probe.c - the core's host build as a shared library for the Python tests:
 * load a scene in its wire encoding, render a row, and read back what was
 * decided at each pixel (fr_probe.h). Built by `make out/test/libfrprobe.so`. */
#include "../../firmware/core/fr_render.h"
#include "../../firmware/proto/fr_scene_decode.h"
#include "fr_probe.h"

fr_probe_rec fr_probe_row[4096];

static fr_scene scene;
static fr_renderer renderer;

int fr_probe_load(const uint8_t *header, size_t nh, const uint8_t *spheres, size_t ns)
{
    const char *bad = "";
    uint16_t received = 0;
    int err = fr_scene_decode_header(&scene, header, nh, &bad);
    if (err == FR_OK && ns) err = fr_scene_decode_spheres(&scene, &received, spheres, ns, &bad);
    if (err == FR_OK && received != scene.nspheres) err = FR_ERR_INVAL;
    if (err == FR_OK) err = fr_render_begin(&renderer, &scene);
    return err;
}

int fr_probe_row_render(uint16_t j, uint8_t *rgb, fr_probe_rec *out)
{
    int i, err;
    for (i = 0; i < scene.width; i++) {
        memset(&fr_probe_row[i], 0, sizeof fr_probe_row[i]);
        fr_probe_row[i].k = -1;
    }
    err = fr_render_row(&renderer, j, rgb);
    memcpy(out, fr_probe_row, sizeof(fr_probe_rec) * scene.width);
    return err;
}
