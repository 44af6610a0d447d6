/* fr_config.h - compile-time limits and features, the one place to change them.
 *
 * A board that never needs an effect can compile it out
 * (-DFR_FEATURE_HIGHLIGHTS=0); the device announces what it has in HELLO and
 * refuses a scene that asks for more, so nothing is ever silently downgraded.
 * Limits size the static buffers the port supplies; they are announced in
 * HELLO too, and the host refuses a scene that exceeds them before sending. */
#ifndef FR_CONFIG_H
#define FR_CONFIG_H

/* Number profile (docs/numerics.md, "Profiles"): fx64 wide fixed point with
 * an exact discriminant (default), fx32 32-bit registers only with
 * FR_FX32_FRAC fraction bits, f32 IEEE single precision. The ids are the
 * HELLO profile byte (the wire has no other names for them). */
#define FR_NUM_FX64 1
#define FR_NUM_FX32 2
#define FR_NUM_F32  3
#ifndef FR_PROFILE
#define FR_PROFILE FR_NUM_FX64
#endif
#ifndef FR_FX32_FRAC
#define FR_FX32_FRAC 12
#endif

#ifndef FR_FEATURE_DIFFUSE
#define FR_FEATURE_DIFFUSE 1      /* Lambert diffuse + ambient */
#endif
#ifndef FR_FEATURE_SHADOWS
#define FR_FEATURE_SHADOWS 1      /* hard shadows on spheres and plane */
#endif
#ifndef FR_FEATURE_HIGHLIGHTS
#define FR_FEATURE_HIGHLIGHTS 1   /* Blinn-Phong highlights */
#endif
#ifndef FR_FEATURE_MULTILIGHT
#define FR_FEATURE_MULTILIGHT 1   /* more than one light */
#endif

#if (FR_FEATURE_SHADOWS || FR_FEATURE_HIGHLIGHTS) && !FR_FEATURE_DIFFUSE
#error "shadows and highlights need FR_FEATURE_DIFFUSE"
#endif

/* Maximum spheres in a scene (<= 65535). */
#ifndef FR_MAX_SPHERES
#define FR_MAX_SPHERES 256
#endif
/* Maximum lights (1..4); 1 when FR_FEATURE_MULTILIGHT is off. */
#ifndef FR_MAX_LIGHTS
#if FR_FEATURE_MULTILIGHT
#define FR_MAX_LIGHTS 4
#else
#define FR_MAX_LIGHTS 1
#endif
#endif
/* Plane shadows by runs (FK_PLANE_RUNS, fr_run.h): 1 keeps, per light and
 * sphere, the row's run of plane pixels the sphere shadows (4 bytes each), so
 * a plane pixel costs two compares per footprint instead of a segment test.
 * 0 (the Uno: no RAM for them) tests segments at every plane pixel. */
#ifndef FR_BG_RUNS
#define FR_BG_RUNS 1
#endif
#if FR_BG_RUNS != 0 && FR_BG_RUNS != 1
#error "FR_BG_RUNS must be 0 or 1"
#endif
/* Flat pixels without depth: 1 takes roots at a flat pixel only where a
 * second sphere hits it (fr_render_row, FK_FLAT_CLASS); 0 (the Uno: the bytes
 * do not fit its flash) takes one at every hit. The same pixels either way. */
#ifndef FR_FLAT_NO_ROOT
#define FR_FLAT_NO_ROOT 1
#endif
#if FR_FLAT_NO_ROOT != 0 && FR_FLAT_NO_ROOT != 1
#error "FR_FLAT_NO_ROOT must be 0 or 1"
#endif
/* Maximum image width in pixels (<= 4096): sizes the line buffer. */
#ifndef FR_MAX_WIDTH
#define FR_MAX_WIDTH 4096
#endif

#if FR_MAX_LIGHTS < 1 || FR_MAX_LIGHTS > 4
#error "FR_MAX_LIGHTS must be 1..4"
#endif
#if FR_MAX_WIDTH < 1 || FR_MAX_WIDTH > 4096
#error "FR_MAX_WIDTH must be 1..4096"
#endif

/* Effect bits: one name for an effect wherever it is a bit, in a scene's
 * effects (shadows and highlights each require diffuse) and in the features
 * HELLO announces (docs/protocol.md; multilight only there). FR_FEATURE_x above
 * is the build switch that compiles effect FR_FX_x in or out. */
#define FR_FX_DIFFUSE    0x01u
#define FR_FX_SHADOWS    0x02u
#define FR_FX_HIGHLIGHTS 0x04u
#define FR_FX_MULTILIGHT 0x08u
#define FR_FX_COMPILED \
    ((FR_FEATURE_DIFFUSE ? FR_FX_DIFFUSE : 0u) | \
     (FR_FEATURE_SHADOWS ? FR_FX_SHADOWS : 0u) | \
     (FR_FEATURE_HIGHLIGHTS ? FR_FX_HIGHLIGHTS : 0u) | \
     (FR_FEATURE_MULTILIGHT ? FR_FX_MULTILIGHT : 0u))

#endif
