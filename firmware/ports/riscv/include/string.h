/* string.h - the five <string.h> functions the firmware calls, for a
 * toolchain that ships no C library headers (Debian's riscv64-unknown-elf gcc
 * without picolibc). common/mini_libc.c defines them. */
#ifndef FIXRAY_MINI_STRING_H
#define FIXRAY_MINI_STRING_H
#include <stddef.h>

void *memcpy(void *restrict dst, const void *restrict src, size_t n);
void *memmove(void *dst, const void *src, size_t n);
void *memset(void *dst, int c, size_t n);
int memcmp(const void *a, const void *b, size_t n);
size_t strlen(const char *s);

#endif
