/* memory.ld - nRF51822 QFAA as on the micro:bit v1: 256 KB flash, 16 KB RAM. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}
/* The deepest call chain (main 24 -> fr_device_run 24 -> fr_device_handle 48
 * -> do_render 72 -> fr_render_row 336 -> shade_hit 512 -> segment_blocked 184
 * -> fr_isqrt128 48 -> fr_isqrt64 40 -> fr_rsqrt32 20, plus an interrupt
 * frame) needs about 1.35 KB by gcc -fstack-usage (-Os, Cortex-M0); this is
 * what is left of 8 KB after .data and .bss, with one plane-shadow row slot
 * per light (FR_BG_SLOTS=1). */
STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 1416;
INCLUDE sections.ld
