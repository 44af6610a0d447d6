/* memory.ld - nRF51822 QFAA as on the micro:bit v1: 256 KB flash, 16 KB RAM. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}
/* The deepest call chain (fr_device_handle 96 -> fr_render_row 176 -> shade_hit
 * 336 -> segment_blocked 256 -> fr_mul128 72 -> libgcc, plus an interrupt
 * frame) needs about 1.1 KB by gcc -fstack-usage (-Os, Cortex-M0); this is
 * what is left of 8 KB after .data and .bss. */
STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 1448;
INCLUDE sections.ld
