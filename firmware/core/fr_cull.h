/* fr_cull.h - conservative screen-space bounds, so a pixel only does work for
 * the spheres that can reach it.
 *
 * A point P of a sphere seen from an eye E (the viewer, or a light for
 * shadows) on a segment that ends on the plane z = 0 has 0 <= P.z < E.z, and
 * its central projection from E onto the plane is the pixel it can affect.
 * The projection of the sphere's bounding box, clipped to that slab, is
 * convex and contains every such pixel; its corners bound it. A box is only
 * ever too large, never too small: pixels inside still run the exact test,
 * so images are bit-identical with culling off (FR_NO_CULLING). */
#ifndef FR_CULL_H
#define FR_CULL_H

#include "fr_scene.h"

/* Inclusive pixel bounds. x0 > x1 is empty. */
typedef struct {
    int16_t x0, x1, y0, y1;
} fr_box;

#define FR_BOX_MIN (-2)
#define FR_BOX_MAX 4098

/* Bounds of the pixels whose segment towards eye can meet the sphere. */
fr_box fr_cull_sphere(const int32_t eye[3], const int32_t center[3], int32_t radius);

FR_INLINE bool fr_box_has_row(const fr_box *b, int j)
{
    return b->x0 <= b->x1 && b->y0 <= j && j <= b->y1;
}

FR_FAST_INLINE bool fr_box_overlap(const fr_box *a, const fr_box *b)   /* per shadow candidate */
{
    return a->x0 <= b->x1 && b->x0 <= a->x1 && a->y0 <= b->y1 && b->y0 <= a->y1 &&
           a->x0 <= a->x1 && b->x0 <= b->x1;
}

#endif
