/* memory.ld - nRF51822 QFAA as on the micro:bit v1: 256 KB flash, 16 KB RAM. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}
/* The deepest call chain (main 24 -> fr_device_run 24 -> fr_device_feed 8
 * -> fr_device_handle 48 -> do_render 72 -> fr_render_row 200 -> shade_hit 400
 * -> segment_blocked 240 -> fr_isqrt128 56 -> fr_isqrt64 40 -> fr_rsqrt32 20
 * = 1132 bytes by gcc -fcallgraph-info=su, -Os, Cortex-M0), plus an exception
 * frame (32) and uart0_irq's (12), needs 1176 bytes; this is what is left of
 * 8 KB after .data and .bss (plane-shadow runs included, FR_BG_RUNS=1): 72
 * bytes to spare. */
STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 1248;
INCLUDE sections.ld
