/* uno_rom.h - the AVR's constants in flash: the core's FR_ROM hooks
 * (firmware/core/fr_util.h) bound to avr-libc's PROGMEM and pgm_read_*.
 *
 * Included before every source of the Uno image (uno.mk: -include), so the
 * CRC table, fx64's square-root knots and every error, profile and board
 * name stay in flash instead of being copied into the 2 KB of RAM at
 * start-up (they took 330 bytes there, the knots 98 more).
 * PSTR is a GNU statement expression; avr-libc marks it __extension__, so
 * -pedantic accepts it. */
#ifndef UNO_ROM_H
#define UNO_ROM_H
#include <avr/pgmspace.h>

#define FR_ROM PROGMEM
#define FR_ROM_READ_U8(p) pgm_read_byte(p)
#define FR_ROM_READ_U16(p) pgm_read_word(p)
#define FR_ROM_READ_U32(p) pgm_read_dword(p)
#define FR_STR(s) PSTR(s)
/* the tables are in flash (fr_fixed.c's assembly reads the knots with LPM) */
#define FR_ROM_IS_FLASH 1

#endif
