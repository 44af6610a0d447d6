/* fr_crc32.h - CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320, init and
 * final xor 0xFFFFFFFF): the same value as zlib.crc32 on the host. A 16-entry
 * nibble table: 64 bytes of flash, fast enough for a UART. */
#ifndef FR_CRC32_H
#define FR_CRC32_H
#include <stdint.h>
#include <stddef.h>

#define FR_CRC32_INIT 0xFFFFFFFFu
/* Feed bytes into a running register (start from FR_CRC32_INIT). */
uint32_t fr_crc32_update(uint32_t reg, const uint8_t *p, size_t n);
/* The CRC of the bytes fed so far. */
#define FR_CRC32_FINAL(reg) ((reg) ^ 0xFFFFFFFFu)

#endif
