/* fr_num.h - the number-kernel contract: what every profile's kernel
 * (fr_num_fx64.h, fr_num_fx32.h, fr_num_f32.h) provides to fr_render.c, which
 * holds everything else (row loop, active lists, culling, shading combine).
 * -DFR_PROFILE=FR_NUM_FX32 and so on (fr_config.h) picks the kernel; the
 * prototypes below are repeated after it, so a kernel whose signature drifts
 * does not compile. Bounds and their derivations: docs/numerics.md; the
 * contract as a table: docs/firmware.md.
 *
 * Types (each kernel's own representation):
 *   fk_key    a root numerator: t = key / a with a = |d|^2 the ray's, the same
 *             for every sphere on a ray, so the nearest hit has the least key
 *   fk_frac   a shading factor (N.L, H.N, pow), FK_ONE is 1.0
 *   fk_unit   a unit vector in fk_frac's fraction (an array of 3)
 *   fk_frame  per-frame constants          fk_prep  per-sphere constants
 *   fk_ray    the current pixel's ray       fk_row   a sphere's state along a row
 *   fk_hit    a hit: point, normal, and the last fk_light's light direction
 *   fk_seg    a shadow segment, a point to a light; the kernel may fill it in
 *             lazily on its first test (hence not const in fk_seg_hits)
 *   fk_acc    a pixel's shading sum
 *
 * Every kernel holds the scene's declared range (|coordinate|, R <= 30000
 * world units, Q.12 on the wire); fx32 refuses on the host what its frame
 * format cannot hold (host/fixray/profiles.py). Rounding, per kernel: fx64
 * rounds to nearest (ties up) and is exact where the text says so; fx32 rounds
 * to nearest (ties away from zero) at each reduction; f32 is IEEE binary32.
 *
 * Capabilities: each kernel defines every flag, 0 or 1, and fr_render.c
 * branches on these alone:
 *   FK_NO_LIGHT_BOX  its segment test rejects a far sphere as cheaply as the
 *                    footprint box would: a sphere hit tests the row's shadow
 *                    candidates without the box of its own footprint
 *   FK_PLANE_RUNS       it provides plane shadows by runs (fk_run_*, fr_run.h),
 *                    used where the build keeps them (FR_BG_RUNS)
 *   FK_FLAT_CLASS    it classifies a hit without its root (fk_pixel_flat,
 *                    fk_key_back), used where the build wants it
 *                    (FR_FLAT_NO_ROOT)
 *   FK_HIT_FAR       it rejects a hit's shadow candidates by their distance
 *                    from the light before the segment is made (fk_hit_far) */
#ifndef FR_NUM_H
#define FR_NUM_H

#include "fr_config.h"

#if FR_PROFILE == FR_NUM_FX64
#include "fr_num_fx64.h"
#elif FR_PROFILE == FR_NUM_FX32
#include "fr_num_fx32.h"
#elif FR_PROFILE == FR_NUM_F32
#include "fr_num_f32.h"
#else
#error "FR_PROFILE must be FR_NUM_FX64, FR_NUM_FX32 or FR_NUM_F32"
#endif

#if !defined(FK_NO_LIGHT_BOX) || !defined(FK_PLANE_RUNS) || !defined(FK_FLAT_CLASS) || \
    !defined(FK_HIT_FAR) || !defined(FR_PROFILE_NAME)
#error "a kernel defines FR_PROFILE_NAME and every capability flag (fr_num.h)"
#endif

/* The frame's constants (fx32: its one fixed format, from the scene's extent). */
FR_INLINE void fk_frame_init(const fr_scene *s, fk_frame *f);
/* Sphere sp's constants (fr_render_begin, once per frame). */
FR_INLINE void fk_prep_sphere(const fr_scene *s, const fk_frame *f, const fr_sphere *sp,
                              fk_prep *p);
/* The ray of column 0 of row j, and the step to the next column. */
FR_INLINE void fk_ray_row(const fr_scene *s, const fk_frame *f, uint16_t j, fk_ray *r);
FR_INLINE void fk_ray_next(fk_ray *r);
/* A sphere's row state at the pixel whose ray is r (when it joins the active set). */
FR_INLINE void fk_row_start(const fk_prep *p, fk_row *st, const fk_ray *r);
/* 0 no hit, 1 outer, 2 inner, with the root numerator in *key, clamped to
 * [0, a]; steps st to the next pixel. fx64 classifies on the exact
 * discriminant, its key's root to 2^-30 relative; fx32 on the discriminant
 * reduced to F + 1 bits, two words within the rounding of tangency. */
FR_INLINE int fk_pixel(const fk_prep *p, fk_row *st, const fk_ray *r, fk_key *key);
#if FR_FLAT_NO_ROOT && FK_FLAT_CLASS
/* fk_pixel's class without the key, the root skipped (a flat pixel needs
 * no depth until a second sphere hits it), keeping in *b (unless NULL) what
 * fk_key_back needs for the key of that pixel later: the second hit asks for
 * both. fk_back is the kernel's type. */
FR_INLINE int fk_pixel_flat(const fk_prep *p, fk_row *st, const fk_ray *r, fk_back *b);
FR_INLINE fk_key fk_key_back(const fk_back *b, const fk_prep *p, const fk_ray *r, int hit);
#endif
/* The hit at key on ray r: point, normal (reversed for an inner hit), each
 * normal component within 1.0. st is the sphere's row state, already stepped
 * past the pixel (fx32 forms the normal from it; the others do not need it).
 * Bounds: fx64 p to 2^-14 + |d| 2^-28 units, N to e_p / R + 2^-26; fx32 p on
 * the sphere to R 2^-F (docs/numerics.md). */
FR_INLINE void fk_hit_at(const fr_scene *s, const fk_frame *f, const fk_prep *pp,
                         const fr_sphere *sp, const fk_row *st, bool inner, fk_key key,
                         const fk_ray *r, fk_hit *h);
/* floor of the hit point's height in coordinate units (Q.12), for the
 * "below the light" test of fr_render.c (which allows a unit either way) */
FR_INLINE int32_t fk_hit_floor_z(const fk_hit *h);
/* N.L for light l, unclamped (<= 0: no term; fr_render.c clamps it to
 * FK_ONE); lu gets unit(L - p) where the kernel forms it (fx64 keeps its
 * pieces in h instead). fx64 within e_p/R + e_p/|L - p| + 2^-25. */
FR_INLINE fk_frac fk_light(const fr_scene *s, const fk_frame *f, fk_hit *h, int l, fk_unit lu);
/* H.N for the last fk_light's light: the Blinn-Phong half vector's cosine
 * (fx32: its square), in units of FK_HALF_ONE (FK_ONE unless the kernel says). */
#ifndef FK_HALF_ONE
#define FK_HALF_ONE FK_ONE
#endif
FR_INLINE fk_frac fk_half(fk_hit *h, const fk_unit lu);
/* x^n for 0 <= x <= FK_HALF_ONE, n >= 1, by squaring: each product rounded to
 * nearest (ties up), so the error grows with log2 n, not n (fx32: x is the
 * cosine squared, and the result is in Q.15 too). */
FR_INLINE fk_frac fk_pow(fk_frac x, uint16_t n);
/* out = colour * (ka + sum kd N.L (kd * sd where shadowed)) + 255 ks sum hf,
 * rounded to nearest and clamped to 255 (never wraps: the sums have room for
 * every coefficient up to 2.0 and FR_MAX_LIGHTS lights) */
FR_INLINE void fk_acc_init(fk_acc *a, const fr_scene *s, const fr_sphere *sp, const fk_prep *pp);
FR_INLINE void fk_acc_diffuse(fk_acc *a, bool lit, fk_frac fctr);
FR_INLINE void fk_acc_spec(fk_acc *a, fk_frac hf);
FR_INLINE void fk_acc_out(const fk_acc *a, uint8_t out[3]);
/* The segment from hit h (after fk_light(.., l, ..)) or from plane pixel (i, j) to light l. */
FR_INLINE void fk_seg_from_hit(fk_seg *g, const fr_scene *s, const fk_frame *f,
                               const fk_hit *h, int l);
FR_INLINE void fk_seg_from_bg(fk_seg *g, const fr_scene *s, const fk_frame *f, int l,
                              uint16_t i, uint16_t j);
/* Does sphere sp meet the segment strictly inside its eps window (eps = 1/256
 * world unit at both ends)? */
FR_INLINE bool fk_seg_hits(fk_seg *g, const fr_sphere *sp, const fk_prep *pp);
#if FK_HIT_FAR
/* What hit h's candidates share for light l, then: is sphere pp too far from
 * the light to block h's segment? (true only where fk_seg_hits is false) */
FR_INLINE uint32_t fk_hit_far_bound(const fk_hit *h, int l);
FR_INLINE bool fk_hit_far(const fk_hit *h, uint32_t bound, const fk_prep *pp);
/* After every fk_prep_sphere: the frame's share of that test, for whole spheres;
 * then is sphere k's hit (inner: from inside) lit by light l clear of every
 * other sphere? (true only where every fk_seg_hits is false) */
FR_INLINE void fk_frame_prep(const fr_scene *s, fk_frame *f, const fk_prep *prep);
FR_INLINE bool fk_hit_clear(const fk_frame *f, int l, int k, bool inner);
#endif

#if FK_PLANE_RUNS
/* Row j's plane-shadow function for light L and sphere sp over pixels
 * [x0, x1]; false where a run does not decide (then the segment test does).
 * fk_run_at, fk_run_nonneg, fk_run_gt: fr_run.h. */
FR_INLINE bool fk_run_setup(const int32_t *L, const fr_sphere *sp, int32_t x0, int32_t x1,
                             int32_t j, fk_run *g);
#endif

#endif
