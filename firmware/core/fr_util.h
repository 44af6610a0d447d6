/* fr_util.h - the few compiler and assertion hooks the core uses.
 *
 * Every macro here can be overridden before inclusion (or with -D), so a port
 * can route assertions to its own handler or drop them altogether, in the
 * manner of littlefs's lfs_util.h. The core includes nothing beyond
 * <stdint.h>, <stddef.h>, <stdbool.h> and <string.h>. */
#ifndef FR_UTIL_H
#define FR_UTIL_H

#include <stdint.h>
#include <stddef.h>
#include <stdbool.h>
#include <string.h>

#include "fr_rom.h"   /* FR_ROM, FR_STR: constants kept in flash where a port asks */

/* Fallible functions return a negative fr_err; ignoring one is a bug. */
#ifndef FR_WARN_UNUSED
#if defined(__GNUC__) || defined(__clang__)
#define FR_WARN_UNUSED __attribute__((warn_unused_result))
#else
#define FR_WARN_UNUSED
#endif
#endif

/* Internal invariants. Off by default: the core validates its inputs and
 * reports errors by return code, so an assertion firing means a core bug. */
#ifndef FR_ASSERT
#ifdef FR_NO_ASSERT
#define FR_ASSERT(x) ((void)0)
#elif defined(FR_ASSERT_HOOK)
void FR_ASSERT_HOOK(const char *file, int line);
#define FR_ASSERT(x) ((x) ? (void)0 : FR_ASSERT_HOOK(__FILE__, __LINE__))
#else
#define FR_ASSERT(x) ((void)0)
#endif
#endif

#ifndef FR_INLINE
#define FR_INLINE static inline
#endif

/* Keeps a helper's locals off the stack of its caller's deepest path: on a
 * 16 KB board the stack is budgeted to the byte (docs/numerics.md). */
#ifndef FR_NOINLINE
#if defined(__GNUC__) || defined(__clang__)
#define FR_NOINLINE __attribute__((noinline))
#else
#define FR_NOINLINE
#endif
#endif

#endif
