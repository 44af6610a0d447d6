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

/* Constant tables and strings. On a Harvard machine (AVR) a plain `const`
 * object still takes RAM, since the C start-up code copies .data there; a
 * port keeps them in flash instead by defining, before inclusion (e.g. with
 * -include), FR_ROM (avr-libc: PROGMEM), the readers FR_ROM_READ_U8 and
 * FR_ROM_READ_U32 (pgm_read_byte, pgm_read_dword) and FR_STR (PSTR: a string
 * literal placed in FR_ROM, usable inside functions only). Everywhere else
 * they are plain const data and plain loads. Whatever holds an FR_STR pointer
 * (an error's field name, the port's board and tick unit names) reads its
 * bytes through FR_ROM_READ_U8 only. */
#ifndef FR_ROM
#define FR_ROM
#endif
#ifndef FR_ROM_READ_U8
#define FR_ROM_READ_U8(p) (*(const uint8_t *)(p))
#endif
#ifndef FR_ROM_READ_U32
#define FR_ROM_READ_U32(p) (*(const uint32_t *)(p))
#endif
#ifndef FR_STR
#define FR_STR(s) (s)
#endif

/* Length of an FR_STR string. */
FR_INLINE size_t fr_rom_strlen(const char *s)
{
    size_t n = 0;
    while (FR_ROM_READ_U8(s + n) != 0) n++;
    return n;
}

#endif
