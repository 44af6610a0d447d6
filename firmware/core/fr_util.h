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

/* Two strengths of forced inlining, so no helper has to pick its own:
 * FR_ALWAYS_INLINE on every target, for helpers whose call costs more than
 * their body everywhere (shifts and products of 32-bit words);
 * FR_FAST_INLINE for the wide helpers whose call would cost as much as their
 * body on a core without a widening multiply, except on the AVR, where
 * flash comes first and they stay calls. */
#ifndef FR_ALWAYS_INLINE
#if defined(__GNUC__) || defined(__clang__)
#define FR_ALWAYS_INLINE static inline __attribute__((always_inline))
#else
#define FR_ALWAYS_INLINE static inline
#endif
#endif
#ifndef FR_FAST_INLINE
#if (defined(__GNUC__) || defined(__clang__)) && !defined(__AVR__)   /* AVR: flash first */
#define FR_FAST_INLINE static inline __attribute__((always_inline))
#else
#define FR_FAST_INLINE static inline
#endif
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

/* A Thumb-1-only core (ARMv6-M: Cortex-M0/M0+): no CLZ, no 32x32 -> 64 multiply. */
#if defined(__ARM_ARCH_ISA_THUMB) && __ARM_ARCH_ISA_THUMB == 1 && !defined(__ARM_ARCH_ISA_ARM)
#define FR_THUMB1 1
#else
#define FR_THUMB1 0
#endif

/* Count of leading zero bits of a non-zero 32-bit value. The compiler's
 * builtin is one instruction where the core has CLZ and a short library
 * routine where it has not (AVR); on ARMv6-M, whose libgcc routine is a
 * search, two halvings and a 256-byte table (fr_clz32_table, fr_fixed.c) are
 * cheaper (docs/performance.md measures it); elsewhere 32 - fr_bits32
 * (fr_fixed.h), by halving. */
unsigned fr_clz32_table(uint32_t x);   /* 32 for 0 */
extern const uint8_t fr_clz8[256];     /* leading zeros of a byte */
/* fr_clz32_table's body, in line where it is FR_CLZ32: a call would cost as
 * much again (the shading takes several a pixel) */
FR_ALWAYS_INLINE unsigned fr_clz32_by_table(uint32_t x)
{
    unsigned n = 0;
    if ((x >> 16) == 0) { n = 16; x <<= 16; }
    if ((x >> 24) == 0) { n += 8; x <<= 8; }
    return n + fr_clz8[x >> 24];
}
#ifndef FR_CLZ32
#if FR_THUMB1
#define FR_CLZ32(x) fr_clz32_by_table(x)
#elif (defined(__GNUC__) || defined(__clang__)) && defined(__SIZEOF_INT__) && __SIZEOF_INT__ < 4
/* a 16-bit int (AVR): __builtin_clz would take the low half only */
#define FR_CLZ32(x) ((unsigned)__builtin_clzl(x))
#elif defined(__GNUC__) || defined(__clang__)
#define FR_CLZ32(x) ((unsigned)__builtin_clz(x))
#else
#define FR_CLZ32(x) (32u - fr_bits32(x))
#endif
#endif

/* Before a per-pixel loop over three components: GCC -Os keeps such a
 * loop's values in stack arrays on Thumb-1's eight low registers, where the
 * three bodies written out keep them in registers (fewer instructions;
 * elsewhere the compiler's choice stands). */
#ifndef FR_UNROLL3
#if FR_THUMB1 && defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 8
#define FR_UNROLL3 _Pragma("GCC unroll 3")
#else
#define FR_UNROLL3
#endif
#endif

/* Does the core have a 32x32 -> 64 multiply instruction? Without one
 * (ARMv6-M, AVR) the compiler calls a full 64x64 routine for every widening
 * product; the core then builds them from 16-bit halves (fr_umul32), about a
 * third of the cost. Override with -DFR_SLOW_WIDE_MUL=0/1. */
#ifndef FR_SLOW_WIDE_MUL
#if FR_THUMB1 || defined(__AVR__)
#define FR_SLOW_WIDE_MUL 1
#else
#define FR_SLOW_WIDE_MUL 0
#endif
#endif

#endif
