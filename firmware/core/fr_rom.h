/* fr_rom.h - where constant tables and strings live (included by fr_util.h).
 *
 * On a Harvard machine (AVR) a plain `const`
 * object still takes RAM, since the C start-up code copies .data there; a
 * port keeps them in flash instead by defining, before inclusion (e.g. with
 * -include), FR_ROM (avr-libc: PROGMEM), the readers FR_ROM_READ_U8,
 * FR_ROM_READ_U16 and FR_ROM_READ_U32 (pgm_read_byte, _word, _dword) and FR_STR (PSTR: a string
 * literal placed in FR_ROM, usable inside functions only). Everywhere else
 * they are plain const data and plain loads. Whatever holds an FR_STR pointer
 * (an error's field name, the port's board and tick unit names) reads its
 * bytes through FR_ROM_READ_U8 only. */
#ifndef FR_ROM_H
#define FR_ROM_H

#include <stdint.h>
#include <stddef.h>

#ifndef FR_ROM
#define FR_ROM
#endif
#ifndef FR_ROM_READ_U8
#define FR_ROM_READ_U8(p) (*(const uint8_t *)(p))
#endif
#ifndef FR_ROM_READ_U16
#define FR_ROM_READ_U16(p) (*(const uint16_t *)(p))
#endif
#ifndef FR_ROM_READ_U32
#define FR_ROM_READ_U32(p) (*(const uint32_t *)(p))
#endif
#ifndef FR_STR
#define FR_STR(s) (s)
#endif
/* 1 where FR_ROM is program memory that only LPM reads (the AVR's PROGMEM) */
#ifndef FR_ROM_IS_FLASH
#define FR_ROM_IS_FLASH 0
#endif

/* Length of an FR_STR string. */
static inline size_t fr_rom_strlen(const char *s)
{
    size_t n = 0;
    while (FR_ROM_READ_U8(s + n) != 0) n++;
    return n;
}

#endif
