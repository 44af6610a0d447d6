#include "fr_crc32.h"
#include "../core/fr_fixed.h"   /* fr_shr32: on the AVR a 4-bit shift unrolled, not looped */

/* in flash on a board that keeps constants there (FR_ROM, fr_util.h) */
static const uint32_t nibble_table[16] FR_ROM = {
    0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu,
    0x76DC4190u, 0x6B6B51F4u, 0x4DB26158u, 0x5005713Cu,
    0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu,
    0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu
};

uint32_t fr_crc32_update(uint32_t reg, const uint8_t *p, size_t n)
{
    while (n--) {
        reg ^= *p++;
        reg = fr_shr32(reg, 4) ^ FR_ROM_READ_U32(&nibble_table[reg & 15u]);
        reg = fr_shr32(reg, 4) ^ FR_ROM_READ_U32(&nibble_table[reg & 15u]);
    }
    return reg;
}
